" Vim filetype plugin for Coplan task files (*.task).

if exists('b:did_ftplugin')
  finish
endif
let b:did_ftplugin = 1

let s:cpo_save = &cpo
set cpo&vim

setlocal commentstring=//\ %s
" `///` doc comments first so that gq and o continue them as doc comments.
setlocal comments=s1:/*,mb:*,ex:*/,:///,://
setlocal formatoptions-=t formatoptions+=croql
setlocal expandtab shiftwidth=2 softtabstop=2
" gf on an import: "std/x" is in the standard library, other paths are relative to the file.
setlocal suffixesadd=.task
setlocal include=^\\s*import\\s*\"
setlocal includeexpr=coplan#ImportPath(v:fname)

" gq formats through `coplan fmt -` (the whole buffer: gggqG); text with syntax errors comes
" back as it was (the errors are for :make, see compiler/coplan.vim). g:coplan_command names
" the executable (default "coplan").
let &l:formatprg = get(g:, 'coplan_command', 'coplan') . ' fmt --stdin-filename='
      \ . shellescape(expand('%:t') ==# '' ? 'buffer.task' : expand('%:t')) . ' - 2>/dev/null'

let b:undo_ftplugin = 'setlocal commentstring< comments< formatoptions< expandtab< shiftwidth<'
      \ . ' softtabstop< suffixesadd< include< includeexpr< formatprg<'

let &cpo = s:cpo_save
unlet s:cpo_save
