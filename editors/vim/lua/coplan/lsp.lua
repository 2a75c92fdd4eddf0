-- Starts the Coplan language server (`coplan lsp`, JSON-RPC over stdio) for coplan buffers in
-- Neovim 0.7 or later:
--
--   require('coplan.lsp').setup()
--   require('coplan.lsp').setup({ cmd = { '/opt/coplan/bin/coplan', 'lsp' } })
--
-- Options (all optional): cmd, on_attach, capabilities, settings, init_options, root_markers
-- (names whose nearest enclosing directory is the workspace root; default { '.git' }).

local M = {}

local defaults = {
  name = 'coplan',
  cmd = { 'coplan', 'lsp' },
  root_markers = { '.git' },
}

local options = vim.deepcopy(defaults)

-- Clients started with vim.lsp.start_client, by root directory (Neovim 0.7 only; later versions
-- reuse clients through vim.lsp.start).
local clients = {}

local uv = vim.loop

local function exists(path)
  return uv.fs_stat(path) ~= nil
end

local function parent(dir)
  local up = dir:match('^(.*)/[^/]+$')
  if up == nil or up == '' then
    return '/'
  end
  return up
end

--- The nearest directory at or above the file's that holds one of the root markers, else the
--- file's own directory (the working directory for a buffer without a file).
function M.root_dir(fname, markers)
  markers = markers or options.root_markers
  if fname == nil or fname == '' then
    return vim.fn.getcwd()
  end
  local start = vim.fn.fnamemodify(fname, ':p:h')
  local dir = start
  while true do
    for _, marker in ipairs(markers) do
      if exists(dir .. '/' .. marker) then
        return dir
      end
    end
    if dir == '/' then
      break
    end
    dir = parent(dir)
  end
  return start
end

--- The client configuration for a buffer.
function M.config(bufnr)
  local root = M.root_dir(vim.api.nvim_buf_get_name(bufnr), options.root_markers)
  return {
    name = options.name,
    cmd = options.cmd,
    root_dir = root,
    workspace_folders = { { uri = vim.uri_from_fname(root), name = root } },
    on_attach = options.on_attach,
    capabilities = options.capabilities,
    settings = options.settings,
    init_options = options.init_options,
  }
end

local function start_client_07(bufnr, config)
  local id = clients[config.root_dir]
  local client = id and vim.lsp.get_client_by_id(id)
  if client == nil or client.is_stopped() then
    id = vim.lsp.start_client(config)
    if id == nil then
      return nil
    end
    clients[config.root_dir] = id
  end
  vim.lsp.buf_attach_client(bufnr, id)
  return id
end

--- Attaches the buffer to a Coplan client for its root, starting the server if needed.
--- Returns the client id, or nil when the server could not be started.
function M.attach(bufnr)
  if bufnr == nil or bufnr == 0 then
    bufnr = vim.api.nvim_get_current_buf()
  end
  if vim.fn.executable(options.cmd[1]) ~= 1 then
    vim.notify(
      string.format('coplan: %s is not executable; set cmd in require("coplan.lsp").setup()',
        options.cmd[1]),
      vim.log.levels.WARN)
    return nil
  end
  local config = M.config(bufnr)
  if vim.lsp.start ~= nil then
    return vim.lsp.start(config, { bufnr = bufnr })
  end
  return start_client_07(bufnr, config)
end

--- Registers the FileType autocommand and attaches the coplan buffers already open.
function M.setup(opts)
  options = vim.tbl_deep_extend('force', vim.deepcopy(defaults), opts or {})
  local group = vim.api.nvim_create_augroup('coplan_lsp', { clear = true })
  vim.api.nvim_create_autocmd('FileType', {
    group = group,
    pattern = 'coplan',
    desc = 'Start or reuse the Coplan language server',
    callback = function(args)
      M.attach(args.buf)
    end,
  })
  for _, bufnr in ipairs(vim.api.nvim_list_bufs()) do
    if vim.api.nvim_buf_is_loaded(bufnr) and vim.bo[bufnr].filetype == 'coplan' then
      M.attach(bufnr)
    end
  end
end

return M
