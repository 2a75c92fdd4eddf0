-- A real client: Neovim (0.7 or later) starts `coplan lsp`, opens a broken task file and checks
-- the diagnostics, a hover and a go-to-definition it receives. Exits non-zero on failure.
--   COPLAN_BINARY=... COPLAN_TEST_FILE=... nvim --headless --clean -c 'luafile nvim_client.lua'

local binary = os.getenv('COPLAN_BINARY')
local file = os.getenv('COPLAN_TEST_FILE')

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

local published = nil
local bufnr = vim.fn.bufadd(file)
vim.fn.bufload(bufnr)
vim.api.nvim_set_current_buf(bufnr)

local id = vim.lsp.start_client({
  name = 'coplan',
  cmd = { binary, 'lsp' },
  root_dir = vim.fn.fnamemodify(file, ':h'),
  handlers = {
    ['textDocument/publishDiagnostics'] = function(_, result)
      if result and #result.diagnostics > 0 then
        published = result
      end
    end,
  },
})
check(id ~= nil, 'the server did not start')
vim.lsp.buf_attach_client(bufnr, id)

check(vim.wait(10000, function() return published ~= nil end, 20), 'no diagnostics received')
local found = false
for _, d in ipairs(published.diagnostics) do
  if d.code == 'E0102' and d.range.start.line == 7 and d.severity == 1 then
    found = true
  end
end
check(found, 'expected E0102 on line 8, got ' .. vim.inspect(published.diagnostics))

local client = vim.lsp.get_client_by_id(id)
local function at(line, character)
  return { textDocument = { uri = vim.uri_from_bufnr(bufnr) },
           position = { line = line, character = character } }
end

local hover = client.request_sync('textDocument/hover', at(6, 4), 5000, bufnr)
check(hover and hover.result, 'no hover: ' .. vim.inspect(hover))
local text = hover.result.contents.value
check(text:find('The part lies free on the table.', 1, true) ~= nil, 'hover without the doc comment: ' .. text)
check(text:find('predicate loose(p: Part)', 1, true) ~= nil, 'hover without the signature: ' .. text)

local def = client.request_sync('textDocument/definition', at(6, 4), 5000, bufnr)
check(def and def.result, 'no definition: ' .. vim.inspect(def))
local target = def.result[1] or def.result
check(target.range.start.line == 3, 'definition on line ' .. target.range.start.line .. ', expected 3')
check(target.uri == vim.uri_from_bufnr(bufnr), 'definition in ' .. tostring(target.uri))

client.stop()
vim.wait(2000, function() return client.is_stopped() end, 20)
finish(true, 'diagnostics, hover and definition from coplan lsp')
