-- A real client and imported files: Neovim (0.7 or later) starts `coplan lsp` and opens
-- imports/problem.task, whose domain's network (imports/net.task) lacks a table. net.task, not
-- open, gets its E0406; the problem gets a summary at its import pointing there.
--   COPLAN_BINARY=... COPLAN_TEST_DIR=... nvim --headless --clean -c 'luafile nvim_imports.lua'

local binary = os.getenv('COPLAN_BINARY')
local dir = os.getenv('COPLAN_TEST_DIR')

local function finish(ok, message)
  io.stdout:write((ok and 'ok: ' or 'FAIL: ') .. message .. '\n')
  vim.cmd(ok and 'qall!' or 'cquit! 1')
end

local function check(cond, message)
  if not cond then
    finish(false, message)
    error(message)
  end
end

local published = {}  -- file name -> the last list
local bufnr = vim.fn.bufadd(dir .. '/imports/problem.task')
vim.fn.bufload(bufnr)
vim.api.nvim_set_current_buf(bufnr)

local id = vim.lsp.start_client({
  name = 'coplan',
  cmd = { binary, 'lsp' },
  root_dir = dir .. '/imports',
  handlers = {
    ['textDocument/publishDiagnostics'] = function(_, result)
      published[vim.fn.fnamemodify(vim.uri_to_fname(result.uri), ':t')] = result.diagnostics
    end,
  },
})
check(id ~= nil, 'the server did not start')
vim.lsp.buf_attach_client(bufnr, id)

check(vim.wait(10000, function() return published['net.task'] ~= nil and published['problem.task'] ~= nil end, 20),
  'no diagnostics for net.task and problem.task: ' .. vim.inspect(published))
local net = published['net.task']
check(#net == 1 and net[1].code == 'E0406' and net[1].range.start.line == 3,
  'expected E0406 on line 4 of net.task, got ' .. vim.inspect(net))
local summary = published['problem.task'][1]
check(summary ~= nil and summary.message == 'in imported file net.task: 1 error' and summary.severity == 1
  and summary.range.start.line == 1, 'expected a summary on line 2, got ' .. vim.inspect(published['problem.task']))
local related = summary.relatedInformation[1]
check(vim.uri_to_fname(related.location.uri) == vim.fn.resolve(dir .. '/imports/net.task'),
  'the summary points at ' .. vim.inspect(related))

vim.lsp.get_client_by_id(id).stop()
vim.wait(2000, function() return vim.lsp.get_client_by_id(id) == nil end, 20)
finish(true, 'diagnostics of imported files from coplan lsp')
