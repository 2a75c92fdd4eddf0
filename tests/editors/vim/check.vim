" Checks of editors/vim, run by tests/editors/run-vim-tests.sh as
"   vim -Nu NONE -i NONE -es -c "let g:repo = '...' | let g:report = '...'" -S check.vim
"
" 1. The scope assertions of the VS Code grammar tests (editors/vscode/tests/*.test.task) are
"    translated into Vim highlight groups and checked against syntax/coplan.vim, so both
"    highlighters are held to the same token classes.
" 2. Every .task file of the repository, with its indentation removed, is re-indented by
"    indent/coplan.vim and must come back as it was.
" 3. Filetype detection, the filetype plugin's settings and gf on imports.

set nocompatible
let s:failures = []
let s:checked = 0
execute 'set runtimepath^=' . fnameescape(g:repo . '/editors/vim')
filetype plugin indent on
syntax on

function! s:Fail(message) abort
  call add(s:failures, a:message)
endfunction

" TextMate scope (without .coplan) -> Vim groups that stand for it. A scope missing here (the
" punctuation and meta scopes) is not checked.
let s:groups = {
      \ 'comment.line.documentation': ['coplanDocComment'],
      \ 'comment.line.double-slash': ['coplanLineComment'],
      \ 'comment.block': ['coplanBlockComment'],
      \ 'string.quoted.double': ['coplanString'],
      \ 'constant.character.escape': ['coplanEscape'],
      \ 'invalid.illegal.escape': ['coplanBadEscape'],
      \ 'constant.numeric.integer': ['coplanNumber'],
      \ 'constant.numeric.float': ['coplanFloat'],
      \ 'constant.language.boolean': ['coplanBoolean'],
      \ 'keyword.control.import': ['coplanImport'],
      \ 'storage.type': ['coplanDeclaration'],
      \ 'keyword.other.clause': ['coplanClause', 'coplanMethodFor', 'coplanProblemFor'],
      \ 'keyword.control': ['coplanBlock'],
      \ 'keyword.control.conditional': ['coplanConditional'],
      \ 'keyword.operator.logical': ['coplanLogical'],
      \ 'keyword.operator.quantifier': ['coplanQuantifier'],
      \ 'keyword.operator.comparison': ['coplanOperator'],
      \ 'keyword.operator.assignment': ['coplanOperator'],
      \ 'keyword.operator.type.annotation': ['coplanColon'],
      \ 'punctuation.separator.key-value': ['coplanKeyColon'],
      \ 'entity.name.namespace': ['coplanNamespace', 'coplanProblemName'],
      \ 'entity.name.type': ['coplanTypeName', 'coplanTypeRef'],
      \ 'entity.name.type.bn': ['coplanTypeName', 'coplanNetwork'],
      \ 'entity.name.function': ['coplanFunctionName', 'coplanTaskRef', 'coplanCapability'],
      \ 'entity.name.function.method': ['coplanMethodName'],
      \ 'entity.name.function.call': ['coplanCall'],
      \ 'entity.name.variable.node': ['coplanNodeName'],
      \ 'variable.other.member.node': ['coplanNodeRef', 'coplanGivenNode'],
      \ 'variable.other.constant': ['coplanObjectName'],
      \ 'variable.other.enummember': ['coplanValue'],
      \ 'variable.parameter': ['coplanParam', 'coplanMethodParam', 'coplanPerformer'],
      \ 'variable.other': ['coplanIdentifier'],
      \ }

" The groups for a scope: those of its longest prefix in s:groups.
function! s:GroupsOf(scope) abort
  let name = substitute(a:scope, '\.coplan$', '', '')
  while name !=# ''
    if has_key(s:groups, name)
      return s:groups[name]
    endif
    let name = name =~# '\.' ? substitute(name, '\.[^.]*$', '', '') : ''
  endwhile
  return []
endfunction

" The groups the most specific checkable scope of a list stands for.
function! s:Expected(scopes) abort
  for scope in reverse(copy(a:scopes))
    let groups = s:GroupsOf(scope)
    if !empty(groups)
      return groups
    endif
  endfor
  return []
endfunction

function! s:GroupAt(lnum, charidx) abort
  let col = byteidx(getline(a:lnum), a:charidx) + 1
  return synIDattr(synID(a:lnum, col, 1), 'name')
endfunction

function! s:CheckAssertions(file) abort
  execute 'silent edit ' . fnameescape(a:file)
  if &filetype !=# 'coplan'
    call s:Fail(a:file . ': filetype is "' . &filetype . '", not coplan')
    return
  endif
  let code_lnum = 0
  for lnum in range(2, line('$'))
    let line = getline(lnum)
    let up = matchlist(line, '^//\(\s*\^[\^ ]*\)\s\+\([^-]*\)\%(-\s*\(.*\)\)\=$')
    let left = matchlist(line, '^//\s*<\(\~*\)\(-\+\)\s\+\([^-]*\)\%(-\s*\(.*\)\)\=$')
    if empty(up) && empty(left)
      let code_lnum = lnum
      continue
    endif
    if !empty(up)
      let marks = '  ' . up[1]
      let ranges = []
      let start = stridx(marks, '^')
      while start >= 0
        let stop = start
        while marks[stop + 1] ==# '^'
          let stop += 1
        endwhile
        call add(ranges, [start, stop])
        let start = stridx(marks, '^', stop + 1)
      endwhile
      let wanted = split(up[2])
      let unwanted = split(get(up, 3, ''))
    else
      let ranges = [[len(left[1]), len(left[1]) + len(left[2]) - 1]]
      let wanted = split(left[3])
      let unwanted = split(get(left, 4, ''))
    endif
    let expected = s:Expected(wanted)
    let excluded = []
    for scope in unwanted
      let excluded += s:GroupsOf(scope)
    endfor
    for [first, last] in ranges
      for charidx in range(first, last)
        let group = s:GroupAt(code_lnum, charidx)
        let where = printf('%s:%d:%d', fnamemodify(a:file, ':t'), code_lnum, charidx + 1)
        let text = strcharpart(getline(code_lnum), charidx, 1)
        if !empty(expected)
          let s:checked += 1
          if index(expected, group) < 0
            call s:Fail(printf('%s %s: "%s" is %s, wanted %s (for %s)', where, string(text), text,
                  \ group ==# '' ? 'not highlighted' : group, join(expected, ' or '), join(wanted)))
          endif
        endif
        if index(excluded, group) >= 0
          let s:checked += 1
          call s:Fail(printf('%s "%s" is %s, which stands for the excluded %s', where, text, group,
                \ join(unwanted)))
        endif
      endfor
    endfor
  endfor
endfunction

function! s:TaskFiles() abort
  let files = []
  for dir in ['stdlib', 'domains']
    let files += globpath(g:repo . '/' . dir, '**/*.task', 0, 1)
  endfor
  return filter(files, 'v:val !~# ''\.test\.task$''')
endfunction

function! s:CheckIndent(file) abort
  let lines = readfile(a:file)
  silent enew!
  setlocal filetype=coplan
  call setline(1, map(copy(lines), 'substitute(v:val, ''^\s*'', '''', '''')'))
  silent normal! gg=G
  let got = getline(1, '$')
  let s:checked += 1
  if got !=# lines
    for i in range(len(lines))
      if get(got, i, '<missing>') !=# lines[i]
        call s:Fail(printf('%s:%d: re-indented as %s, the file has %s', a:file, i + 1,
              \ string(get(got, i, '<missing>')), string(lines[i])))
        break
      endif
    endfor
  endif
  silent bwipeout!
endfunction

function! s:CheckSettings() abort
  let file = g:repo . '/domains/stool/stool.task'
  execute 'silent edit ' . fnameescape(file)
  let want = {'&filetype': 'coplan', 'b:current_syntax': 'coplan', '&commentstring': '// %s',
        \ '&shiftwidth': 2, '&softtabstop': 2, '&expandtab': 1, '&indentexpr': 'GetCoplanIndent(v:lnum)'}
  for [expr, value] in items(want)
    let s:checked += 1
    let got = eval(expr)
    if got !=# value
      call s:Fail(printf('%s is %s, wanted %s', expr, string(got), string(value)))
    endif
  endfor
  let s:checked += 1
  if &comments !~# ':///'
    call s:Fail('&comments lacks ///: ' . &comments)
  endif
  " gf on imports: the standard library and paths relative to the file.
  let s:checked += 2
  let std = coplan#ImportPath('std/baxter')
  if resolve(std) !=# resolve(g:repo . '/stdlib/baxter.task')
    call s:Fail('std/baxter resolves to ' . std)
  endif
  let local = coplan#ImportPath('stool.task')
  if resolve(local) !=# resolve(g:repo . '/domains/stool/stool.task')
    call s:Fail('stool.task resolves to ' . local)
  endif
  silent bwipeout!
endfunction

try
  for s:file in glob(g:repo . '/editors/vscode/tests/*.test.task', 0, 1)
    call s:CheckAssertions(s:file)
  endfor
  for s:file in s:TaskFiles()
    call s:CheckIndent(s:file)
  endfor
  call s:CheckSettings()
catch
  call s:Fail('error: ' . v:exception . ' at ' . v:throwpoint)
endtry

call writefile(s:failures + [printf('%s: %d passed, %d failed', has('nvim') ? 'neovim' : 'vim', s:checked - len(s:failures), len(s:failures))], g:report)
if empty(s:failures) && s:checked > 0
  qall!
endif
cquit!
