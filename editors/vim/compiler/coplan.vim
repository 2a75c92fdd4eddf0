" Vim compiler file for Coplan task files: `:compiler coplan`, then `:make` runs `coplan check`
" on the current file and fills the quickfix list with its errors, warnings and notes.
" g:coplan_command (default "coplan") names the executable; `:make ARGS` passes ARGS on (for
" example `:make --werror` or `:make --no-lints`).

if exists('current_compiler')
  finish
endif
let current_compiler = 'coplan'

if exists(':CompilerSet') != 2
  command -nargs=* CompilerSet setlocal <args>
endif

let s:cpo_save = &cpo
set cpo&vim

execute 'CompilerSet makeprg=' . escape(get(g:, 'coplan_command', 'coplan'), ' \|"')
      \ . '\ check\ --color=never\ $*\ %:S'
" `file:line:col: error[E0102]: message` (warning, note likewise); the source excerpts, carets
" and `= note:` lines under each are left out, and so is the closing count.
CompilerSet errorformat=%f:%l:%c:\ %trror%m,%f:%l:%c:\ %tarning%m,%f:%l:%c:\ %tote:\ %m,%-G%.%#

let &cpo = s:cpo_save
unlet s:cpo_save
