-- Tests of editors/vim/lua/coplan/lsp.lua, run by tests/editors/run-vim-tests.sh as
--   nvim --headless -u NONE -i NONE -c "let g:repo = '...' | let g:report = '...'" -c 'luafile lsp_test.lua'
-- 1. root_dir and the default command;
-- 2. the FileType autocommand with vim.lsp.start (Neovim >= 0.8) and with the 0.7 API
--    (start_client + buf_attach_client, one client per root), both stubbed;
-- 3. when python3 is there: a real stdio session with fake_lsp_server.py standing in for
--    `coplan lsp`, checking initialize's root and didOpen's language id.
local repo = vim.g.repo
local report = vim.g.report
local failures, checked = {}, 0

local function check(ok, message)
  checked = checked + 1
  if not ok then
    table.insert(failures, message)
  end
end

local function eq(got, want, what)
  check(vim.deep_equal(got, want), string.format('%s: got %s, wanted %s', what, vim.inspect(got),
    vim.inspect(want)))
end

vim.opt.runtimepath:prepend(repo .. '/editors/vim')
vim.cmd('filetype plugin indent on')

local tmp = vim.fn.resolve(vim.fn.tempname())
local ws = tmp .. '/ws'
vim.fn.mkdir(ws .. '/.git', 'p')
vim.fn.mkdir(ws .. '/sub/deeper', 'p')
vim.fn.mkdir(tmp .. '/loose', 'p')
local function write(path, text)
  vim.fn.writefile({ text }, path)
  return path
end
local a = write(ws .. '/sub/deeper/a.task', 'domain a;')
local b = write(ws .. '/sub/b.task', 'domain b;')
local loose = write(tmp .. '/loose/c.task', 'domain c;')

local lsp = require('coplan.lsp')

local function run(name, body)
  local ok, err = pcall(body)
  check(ok, name .. ': ' .. tostring(err))
end

local function wipe_all()
  vim.cmd('silent! %bwipeout!')
end

run('root_dir', function()
  eq(lsp.root_dir(a), ws, 'root of a file under a .git directory')
  eq(lsp.root_dir(b), ws, 'root of a file nearer the .git directory')
  eq(lsp.root_dir(loose, { '.no-such-marker' }), tmp .. '/loose', 'root without a marker')
end)

local original = {
  start = vim.lsp.start,
  start_client = vim.lsp.start_client,
  buf_attach_client = vim.lsp.buf_attach_client,
  get_client_by_id = vim.lsp.get_client_by_id,
}
local function restore()
  -- By name: pairs() would skip vim.lsp.start, which Neovim 0.7 does not have.
  for _, k in ipairs({ 'start', 'start_client', 'buf_attach_client', 'get_client_by_id' }) do
    vim.lsp[k] = original[k]
  end
end

run('default command', function()
  lsp.setup()
  vim.cmd('silent edit ' .. vim.fn.fnameescape(a))
  eq(vim.bo.filetype, 'coplan', 'filetype of a .task file')
  eq(lsp.config(0).cmd, { 'coplan', 'lsp' }, 'default cmd')
  eq(lsp.config(0).root_dir, ws, 'config root_dir')
  wipe_all()
end)

run('vim.lsp.start', function()
  local calls = {}
  vim.lsp.start = function(config, opts)
    table.insert(calls, { config = config, opts = opts })
    return 42
  end
  lsp.setup({ cmd = { 'sh', 'lsp' } })
  vim.cmd('silent edit ' .. vim.fn.fnameescape(a))
  local buf = vim.api.nvim_get_current_buf()
  eq(#calls, 1, 'vim.lsp.start calls')
  if calls[1] then
    eq(calls[1].config.cmd, { 'sh', 'lsp' }, 'cmd passed to vim.lsp.start')
    eq(calls[1].config.name, 'coplan', 'client name')
    eq(calls[1].config.root_dir, ws, 'root_dir passed to vim.lsp.start')
    eq(calls[1].opts.bufnr, buf, 'buffer passed to vim.lsp.start')
  end
  restore()
  wipe_all()
end)

run('0.7 API', function()
  local started, attached = {}, {}
  vim.lsp.start = nil
  vim.lsp.start_client = function(config)
    table.insert(started, config)
    return 100 + #started
  end
  vim.lsp.get_client_by_id = function(id)
    return { id = id, is_stopped = function() return false end }
  end
  vim.lsp.buf_attach_client = function(bufnr, id)
    table.insert(attached, { bufnr, id })
    return true
  end
  lsp.setup({ cmd = { 'sh', 'lsp' } })
  vim.cmd('silent edit ' .. vim.fn.fnameescape(a))
  local first = vim.api.nvim_get_current_buf()
  vim.cmd('silent edit ' .. vim.fn.fnameescape(b))
  local second = vim.api.nvim_get_current_buf()
  vim.cmd('silent edit ' .. vim.fn.fnameescape(loose))
  local third = vim.api.nvim_get_current_buf()
  eq(#started, 2, 'clients started for two roots')
  eq(started[1] and started[1].cmd, { 'sh', 'lsp' }, 'cmd passed to start_client')
  eq(started[1] and started[1].root_dir, ws, 'root_dir of the first client')
  eq(started[2] and started[2].root_dir, tmp .. '/loose', 'root_dir of a file outside any repository')
  eq(attached, { { first, 101 }, { second, 101 }, { third, 102 } }, 'buffers attached')
  restore()
  wipe_all()
end)

run('missing server', function()
  local calls = 0
  vim.lsp.start = function() calls = calls + 1 end
  vim.lsp.start_client = function() calls = calls + 1 end
  local notify, warned = vim.notify, nil
  vim.notify = function(message) warned = message end
  lsp.setup({ cmd = { 'coplan-not-installed-anywhere', 'lsp' } })
  vim.cmd('silent edit ' .. vim.fn.fnameescape(a))
  vim.notify = notify
  eq(calls, 0, 'no client for a missing executable')
  check(warned ~= nil and warned:find('coplan%-not%-installed%-anywhere') ~= nil,
    'warning names the missing executable: ' .. tostring(warned))
  restore()
  wipe_all()
end)

if vim.fn.executable('python3') == 1 then
  run('stdio session', function()
    local log = tmp .. '/server.log'
    local server = repo .. '/tests/editors/vim/fake_lsp_server.py'
    lsp.setup({ cmd = { 'python3', server, log } })
    vim.cmd('silent edit ' .. vim.fn.fnameescape(a))
    local function messages()
      local out = {}
      if vim.fn.filereadable(log) == 1 then
        for _, line in ipairs(vim.fn.readfile(log)) do
          table.insert(out, vim.fn.json_decode(line))
        end
      end
      return out
    end
    local function find(method)
      for _, m in ipairs(messages()) do
        if m.method == method then
          return m
        end
      end
    end
    local opened = vim.wait(10000, function() return find('textDocument/didOpen') ~= nil end, 50)
    check(opened, 'the server got no didOpen; it got ' .. vim.inspect(messages()))
    local init = find('initialize')
    eq(init and init.params.rootUri, vim.uri_from_fname(ws), 'rootUri sent in initialize')
    local open = find('textDocument/didOpen')
    eq(open and open.params.textDocument.languageId, 'coplan', 'languageId sent in didOpen')
    eq(open and open.params.textDocument.uri, vim.uri_from_fname(a), 'uri sent in didOpen')
    vim.lsp.stop_client(vim.lsp.get_active_clients())
    vim.wait(5000, function() return #vim.lsp.get_active_clients() == 0 end, 50)
    eq(#vim.lsp.get_active_clients(), 0, 'clients left after stop')
    wipe_all()
  end)
end

vim.fn.delete(tmp, 'rf')
local passed = checked - #failures
local lines = vim.deepcopy(failures)
table.insert(lines, string.format('neovim: %d passed, %d failed', passed, #failures))
vim.fn.writefile(lines, report)
vim.cmd(#failures == 0 and 'qall!' or 'cquit!')
