-- A real client and the workspace index: Neovim (0.7 or later) starts `coplan lsp` on a copy of
-- tests/lsp/workspace, opens the domain and checks a rename that edits the problems (not open),
-- a rename refused with its reason, workspace symbols, a problem created on disk and reported
-- with workspace/didChangeWatchedFiles, the progress of the indexing, and the quick fixes.
--   COPLAN_BINARY=... COPLAN_TEST_DIR=... nvim --headless --clean -c 'luafile nvim_workspace.lua'

local binary = os.getenv('COPLAN_BINARY')
local source = os.getenv('COPLAN_TEST_DIR') .. '/workspace'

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

-- The workspace, copied: the test writes to it.
local root = vim.fn.resolve(vim.fn.tempname())
vim.fn.mkdir(root, 'p')
for _, name in ipairs({ 'cell.task', 'problem_a.task', 'problem_b.task' }) do
  vim.fn.writefile(vim.fn.readfile(source .. '/' .. name), root .. '/' .. name)
end
local function uri(name) return vim.uri_from_fname(root .. '/' .. name) end

local progress = {}
local published = {}
local bufnr = vim.fn.bufadd(root .. '/cell.task')
vim.fn.bufload(bufnr)
vim.api.nvim_set_current_buf(bufnr)
local id = vim.lsp.start_client({
  name = 'coplan',
  cmd = { binary, 'lsp' },
  root_dir = root,
  handlers = {
    ['$/progress'] = function(_, result)
      table.insert(progress, result.value.kind)
    end,
    ['textDocument/publishDiagnostics'] = function(_, result)
      published[result.uri] = result.diagnostics
    end,
  },
})
check(id ~= nil, 'the server did not start')
vim.lsp.buf_attach_client(bufnr, id)
local client = vim.lsp.get_client_by_id(id)
check(vim.wait(10000, function() return published[uri('cell.task')] ~= nil end, 20), 'no diagnostics')

-- The index is built in the background: progress from begin to end.
check(vim.wait(10000, function() return progress[#progress] == 'end' end, 20),
  'no progress end: ' .. vim.inspect(progress))
check(progress[1] == 'begin', 'progress did not begin: ' .. vim.inspect(progress))

local function at(line, character, name)
  return { textDocument = { uri = uri(name or 'cell.task') }, position = { line = line, character = character } }
end
local function count(t) local n = 0 for _ in pairs(t) do n = n + 1 end return n end

-- object X : Part; is line 8 (0-based 7).
local params = at(7, 7)
params.newName = 'Frame'
local r = client.request_sync('textDocument/rename', params, 10000, bufnr)
check(r and r.result and r.result.changes, 'no rename: ' .. vim.inspect(r))
check(count(r.result.changes) == 3, 'rename of X edits ' .. vim.inspect(r.result.changes))
check(#r.result.changes[uri('problem_b.task')] == 2, 'problem_b: ' .. vim.inspect(r.result.changes))

-- ready onto mounted: refused, with the reason.
params = at(10, 10)
params.newName = 'mounted'
r = client.request_sync('textDocument/rename', params, 10000, bufnr)
check(r and r.err and r.err.message:find("'mounted' is already declared", 1, true),
  'rename onto mounted: ' .. vim.inspect(r))

r = client.request_sync('workspace/symbol', { query = 'mount' }, 10000, bufnr)
check(r and r.result and r.result[1] and r.result[1].name == 'mount', 'symbols: ' .. vim.inspect(r))

-- A problem created on disk, reported by the client: the rename reaches it.
vim.fn.writefile({ 'import "cell.task";', 'problem c for cell {', '  agent left : Arm;',
  '  init { ready(X); }', '  tasks { build(X); }', '}' }, root .. '/problem_c.task')
client.notify('workspace/didChangeWatchedFiles', { changes = { { uri = uri('problem_c.task'), type = 1 } } })
params = at(7, 7)
params.newName = 'Frame'
r = client.request_sync('textDocument/rename', params, 10000, bufnr)
check(r and r.result and r.result.changes[uri('problem_c.task')] ~= nil,
  'the new problem is not renamed: ' .. vim.inspect(r))

-- Quick fixes in a draft: a misspelt predicate, and a name of the standard library.
local draft = vim.fn.bufadd(root .. '/draft.task')
vim.fn.bufload(draft)
vim.api.nvim_buf_set_lines(draft, 0, -1, false,
  { 'import "cell.task";', 'object Y : Part;', 'init { redy(Y); loose(Y); }' })
vim.lsp.buf_attach_client(draft, id)
check(vim.wait(10000, function() return published[uri('draft.task')] ~= nil end, 20), 'no draft diagnostics')
r = client.request_sync('textDocument/codeAction', {
  textDocument = { uri = uri('draft.task') },
  range = { start = { line = 2, character = 0 }, ['end'] = { line = 2, character = 27 } },
  context = { diagnostics = {} } }, 10000, draft)
check(r and r.result, 'no code actions: ' .. vim.inspect(r))
local titles = {}
for _, a in ipairs(r.result) do titles[a.title] = a.isPreferred or false end
check(titles["Change to 'ready'"] == true, 'no preferred change to ready: ' .. vim.inspect(titles))
check(titles['Add `import "std/assembly";`'] == true, 'no import of std/assembly: ' .. vim.inspect(titles))

client.stop()
vim.wait(2000, function() return client.is_stopped() end, 20)
vim.fn.delete(root, 'rf')
finish(true, 'workspace rename, symbols, watched files, progress and quick fixes from coplan lsp')
