" Vim indent file for Coplan task files: one 'shiftwidth' per open brace, and one more for the
" continuation lines of a statement that has not ended yet (a `choose` or `given` line).

if exists('b:did_indent')
  finish
endif
let b:did_indent = 1

setlocal indentexpr=GetCoplanIndent(v:lnum)
setlocal indentkeys=0{,0},0),!^F,o,O,e
setlocal autoindent nosmartindent nocindent nolisp

let b:undo_indent = 'setlocal indentexpr< indentkeys< autoindent< smartindent< cindent< lisp<'

if exists('*GetCoplanIndent')
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

" Whether the start of line lnum is inside a block comment (known only with syntax on).
function! s:InBlockComment(lnum) abort
  if !exists('g:syntax_on') || !exists('b:current_syntax')
    return 0
  endif
  let col = match(getline(a:lnum), '\S') + 1
  return col > 0 && synIDattr(synID(a:lnum, col, 1), 'name') ==# 'coplanBlockComment'
        \ && getline(a:lnum) !~# '^\s*/\*'
endfunction

" The code of line lnum, without strings and comments.
function! s:Code(lnum) abort
  let line = getline(a:lnum)
  let line = substitute(line, '"\%([^"\\]\|\\.\)*"', '""', 'g')
  let line = substitute(line, '/\*.\{-}\*/', ' ', 'g')
  let line = substitute(line, '/\*.*$', '', '')
  if s:InBlockComment(a:lnum)
    let line = substitute(line, '^.\{-}\*/', '', '')
  endif
  return substitute(line, '//.*$', '', '')
endfunction

" The nearest line above lnum that holds code, or 0.
function! s:PrevCode(lnum) abort
  let lnum = prevnonblank(a:lnum)
  while lnum > 0
    if getline(lnum) !~# '^\s*\%(//\|/\*\)' && !s:InBlockComment(lnum) && s:Code(lnum) =~# '\S'
      return lnum
    endif
    let lnum = prevnonblank(lnum - 1)
  endwhile
  return 0
endfunction

" Whether the code on line lnum finishes a statement or opens a block. A line ending in `}` does
" unless it only closes a value set such as `node N { a, b }` whose statement goes on below.
function! s:Ends(lnum) abort
  let code = s:Code(a:lnum)
  if code =~# '[;{]\s*$' || code =~# '^\s*}'
    return 1
  endif
  return code =~# '}\s*$' && code =~# ';[^{]*}\s*$'
endfunction

" The first line of the statement that line lnum belongs to.
function! s:StatementStart(lnum) abort
  let start = a:lnum
  let above = s:PrevCode(start - 1)
  while above > 0 && !s:Ends(above)
    let start = above
    let above = s:PrevCode(start - 1)
  endwhile
  return start
endfunction

function! GetCoplanIndent(lnum) abort
  if s:InBlockComment(a:lnum)
    return -1
  endif
  let prev = s:PrevCode(a:lnum - 1)
  if prev == 0
    return 0
  endif
  let base = indent(s:StatementStart(prev))
  let code = s:Code(prev)
  if code =~# '{\s*$'
    let ind = base + shiftwidth()
  elseif s:Ends(prev)
    let ind = base
  else
    let ind = base + shiftwidth()
  endif
  if getline(a:lnum) =~# '^\s*}'
    let ind -= shiftwidth()
  endif
  return ind < 0 ? 0 : ind
endfunction

let &cpo = s:cpo_save
unlet s:cpo_save
