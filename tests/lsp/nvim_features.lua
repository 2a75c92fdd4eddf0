-- A real client: Neovim (0.7 or later) asks `coplan lsp` for signature help, folding ranges,
-- semantic tokens, document links and completion in an import path, after editing the buffer
-- with a burst of changes. Exits non-zero on failure.
--   COPLAN_BINARY=... COPLAN_TEST_DIR=... nvim --headless --clean -c 'luafile nvim_features.lua'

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

local last_version = nil
local bufnr = vim.fn.bufadd(dir .. '/nvim_broken.task')
vim.fn.bufload(bufnr)
vim.api.nvim_set_current_buf(bufnr)

local id = vim.lsp.start_client({
  name = 'coplan',
  cmd = { binary, 'lsp' },
  root_dir = dir,
  handlers = {
    ['textDocument/publishDiagnostics'] = function(_, result)
      if result and result.uri == vim.uri_from_bufnr(bufnr) then
        check(last_version == nil or result.version > last_version,
              'a publish for version ' .. tostring(result.version) .. ' after ' .. tostring(last_version))
        last_version = result.version
      end
    end,
  },
})
check(id ~= nil, 'the server did not start')
vim.lsp.buf_attach_client(bufnr, id)
local client = vim.lsp.get_client_by_id(id)
check(vim.wait(10000, function() return last_version ~= nil end, 20), 'no diagnostics received')

-- A burst of edits: each line typed at once; the last version's diagnostics come last.
for i = 1, 10 do
  vim.api.nvim_buf_set_lines(bufnr, 9, 9 + (i > 1 and 1 or 0), false, { 'object X' .. i .. ' : Part;' })
end
local final = vim.lsp.util.buf_versions[bufnr]
check(vim.wait(10000, function() return last_version == final end, 20),
      'the last version ' .. tostring(final) .. ' was not published (last ' .. tostring(last_version) .. ')')

local uri = vim.uri_from_bufnr(bufnr)
local function at(line, character)
  return { textDocument = { uri = uri }, position = { line = line, character = character } }
end

local sig = client.request_sync('textDocument/signatureHelp', at(6, 8), 5000, bufnr)
check(sig and sig.result and sig.result.signatures, 'no signature help: ' .. vim.inspect(sig))
check(sig.result.signatures[1].label == 'predicate loose(p: Part)',
      'signature ' .. vim.inspect(sig.result.signatures[1]))
check(sig.result.activeParameter == 0, 'active parameter ' .. tostring(sig.result.activeParameter))

local folds = client.request_sync('textDocument/foldingRange', { textDocument = { uri = uri } }, 5000, bufnr)
check(folds and folds.result, 'no folding ranges: ' .. vim.inspect(folds))
local init_fold = false
for _, f in ipairs(folds.result) do
  if f.startLine == 5 and f.endLine == 7 then init_fold = true end
end
check(init_fold, 'no fold of init { }: ' .. vim.inspect(folds.result))

local tokens = client.request_sync('textDocument/semanticTokens/full', { textDocument = { uri = uri } }, 5000, bufnr)
check(tokens and tokens.result and #tokens.result.data > 0 and #tokens.result.data % 5 == 0,
      'semantic tokens: ' .. vim.inspect(tokens))

-- An import being written: module paths of the standard library.
vim.api.nvim_buf_set_lines(bufnr, 0, 0, false, { 'import "std/' })
local items = nil
check(vim.wait(5000, function()
  local r = client.request_sync('textDocument/completion', at(0, 12), 5000, bufnr)
  items = r and r.result and (r.result.items or r.result)
  return items ~= nil and #items > 0
end, 50), 'no completion in the import path')
local assembly = false
for _, item in ipairs(items) do
  if item.label == 'std/assembly' then assembly = true end
end
check(assembly, 'std/assembly not offered: ' .. vim.inspect(items))

vim.api.nvim_buf_set_lines(bufnr, 0, 1, false, { 'import "std/assembly";' })
local links = client.request_sync('textDocument/documentLink', { textDocument = { uri = uri } }, 5000, bufnr)
check(links and links.result and #links.result == 1 and links.result[1].target:find('assembly.task', 1, true),
      'document links: ' .. vim.inspect(links))

client.stop()
vim.wait(2000, function() return client.is_stopped() end, 20)
finish(true, 'signature help, folding, semantic tokens, links and import completion from coplan lsp')
