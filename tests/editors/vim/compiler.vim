" `:compiler coplan` and the filetype plugin's formatprg against a real coplan binary, run by
" tests/editors/run-vim-tests.sh as
"   vim -Nu NONE -i NONE -es -c "let g:repo = '...' | let g:report = '...' | let g:coplan_command = '...'" -S compiler.vim
" 1. :make on a file with an error and a warning fills the quickfix list with both, at their
"    line and column, with their type and code, and nothing else (no caret or count lines).
" 2. gq over the whole buffer formats it through `coplan fmt -`; a buffer with a syntax error is
"    left as it was.

set nocompatible
let s:failures = []
execute 'set runtimepath^=' . fnameescape(g:repo . '/editors/vim')
filetype plugin indent on

function! s:Expect(what, got, want) abort
  if a:got !=# a:want
    call add(s:failures, a:what . ': got ' . string(a:got) . ', want ' . string(a:want))
  endif
endfunction

let s:dir = tempname()
call mkdir(s:dir, 'p')
execute 'cd ' . fnameescape(s:dir)

" 1. :make
call writefile(['domain x;', 'type A', 'predicate p(a: A);'], 'broken.task')
edit broken.task
call s:Expect('filetype', &filetype, 'coplan')
compiler coplan
silent make
let s:qf = filter(getqflist(), 'v:val.valid')
call s:Expect('quickfix entries', len(s:qf), 2)
if len(s:qf) == 2
  call s:Expect('error line', s:qf[0].lnum, 2)
  call s:Expect('error column', s:qf[0].col, 7)
  call s:Expect('error type', s:qf[0].type, 'e')
  call s:Expect('error code', s:qf[0].text =~# 'E0001', 1)
  call s:Expect('error file', fnamemodify(bufname(s:qf[0].bufnr), ':t'), 'broken.task')
  call s:Expect('warning line', s:qf[1].lnum, 3)
  call s:Expect('warning type', s:qf[1].type, 'w')
  call s:Expect('warning code', s:qf[1].text =~# 'W0101', 1)
endif
bwipeout!

" :make on a clean file leaves the list empty.
call writefile(['domain x;', 'type A;', 'predicate p(a: A);'], 'clean.task')
edit clean.task
compiler coplan
silent make --no-lints
call s:Expect('clean quickfix entries', len(filter(getqflist(), 'v:val.valid')), 0)
bwipeout!

" 2. formatprg
call writefile(['domain x;', 'type   A;', 'predicate  p(a:A);'], 'messy.task')
edit messy.task
call s:Expect('formatprg set', &l:formatprg =~# ' fmt ', 1)
silent normal! gggqG
call s:Expect('formatted', getline(1, '$'), ['domain x;', 'type A;', 'predicate p(a: A);'])
bwipeout!

call writefile(['domain x;', 'type   A', 'predicate  p(a:A);'], 'bad.task')
edit bad.task
silent normal! gggqG
call s:Expect('left as it was', getline(1, '$'), ['domain x;', 'type   A', 'predicate  p(a:A);'])
bwipeout!

call delete(s:dir, 'rf')
if empty(s:failures)
  call writefile(['compiler and formatprg: ok'], g:report)
  qa!
endif
call writefile(s:failures, g:report)
cquit!
