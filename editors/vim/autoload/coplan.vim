" Helpers for the Coplan filetype plugin.

" The file an import names: `std/x` is x.task in the standard library (g:coplan_stdlib, or the
" stdlib/ folder of the nearest enclosing checkout); other paths are relative to the current file.
function! coplan#ImportPath(fname) abort
  let name = a:fname
  if name !~# '\.task$'
    let name .= '.task'
  endif
  if name =~# '^std/'
    let stdlib = get(g:, 'coplan_stdlib', '')
    if stdlib ==# ''
      let found = finddir('stdlib', expand('%:p:h') . ';')
      let stdlib = found ==# '' ? '' : fnamemodify(found, ':p')
    endif
    return stdlib ==# '' ? name : substitute(stdlib, '/\=$', '/', '') . name[4:]
  endif
  if name =~# '^/'
    return name
  endif
  return expand('%:p:h') . '/' . name
endfunction
