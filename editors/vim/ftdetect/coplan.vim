" Coplan task files. Vim's own filetype.vim claims *.task for taskedit, so the filetype is set
" outright (this runs after the built-in rules) instead of with :setfiletype.
autocmd BufNewFile,BufRead *.task set filetype=coplan
