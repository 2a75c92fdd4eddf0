" Vim syntax file
" Language:   Coplan task files (*.task)
"
" Follows grammar/coplan/grammar.hpp. Only not/and/or/forall/exists/true/false/when are reserved;
" every other keyword is highlighted as one only where it is not used as a name, i.e. when it is
" not directly followed by one of ( , ) : ; = .

if exists('b:current_syntax')
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

syn case match
syn spell notoplevel

" An identifier: ASCII letter, '_' or non-ASCII character, then also digits.
let s:id = '\%([A-Za-z_]\|[^\x01-\x7f]\)\%([A-Za-z0-9_]\|[^\x01-\x7f]\)*'
let s:id_end = '\%([A-Za-z0-9_]\|[^\x01-\x7f]\)\@!'
let s:name_follows = '\%(\s*[(,):;=.]\)\@!'

function! s:Match(group, pattern, ...) abort
  execute 'syn match' a:group string(a:pattern) join(a:000)
endfunction

" ---- Fallbacks first: later items win when several start at the same column. ----------------
call s:Match('coplanIdentifier', s:id)
call s:Match('coplanCall', s:id . '\ze\s*(')

syn match coplanOperator '==\|!=\|='
syn match coplanOperator '=\ze\s*{' nextgroup=coplanValues skipwhite skipnl
syn match coplanDelimiter '[;,.]'
syn match coplanColon ':' nextgroup=coplanTypeRef skipwhite
call s:Match('coplanTypeRef', s:id, 'contained')
syn match coplanKeyColon ':\ze\s*[-0-9]'
call s:Match('coplanNumber', '\%([A-Za-z0-9_.]\|[^\x01-\x7f]\)\@1<!-\=\d\+\%([A-Za-z0-9_]\|[^\x01-\x7f]\|\.\d\)\@!')
call s:Match('coplanFloat', '\%([A-Za-z0-9_.]\|[^\x01-\x7f]\)\@1<!-\=\d\+\%(\.\d\+\%([eE][+-]\=\d\+\)\=\|[eE][+-]\=\d\+\)\%([A-Za-z0-9_]\|[^\x01-\x7f]\)\@!')

" Braces: for syntax folding; `{ a, b }` value sets come in through nextgroup instead.
syn region coplanBraces matchgroup=coplanBrace start='{' end='}' transparent fold

" ---- Names in their roles ------------------------------------------------------------------
" `name: Type` in parameter lists and vars.
call s:Match('coplanParam', s:id . '\ze\s*:\s*' . s:id)
" `v, w: 0.2, 0.8;` in a table: the parents' values.
call s:Match('coplanValue', s:id . '\ze\%(\s*,\s*' . s:id . '\)*\s*:\s*[-0-9]')
" `Network.Node`
call s:Match('coplanNetwork', s:id . '\ze\s*\.\s*' . s:id, 'nextgroup=coplanAccessor skipwhite')
syn match coplanAccessor '\.' contained nextgroup=coplanNodeRef skipwhite
call s:Match('coplanNodeRef', s:id . s:id_end . '\%(\s*\.\)\@!', 'contained')

" ---- Keywords --------------------------------------------------------------------------------
call s:Match('coplanDeclaration', '\<\%(type\|kind\|object\|agent\|predicate\|state\|operator\|task\|method\|bn\|node\|cpt\|problem\|init\|domain\)\>' . s:name_follows)
call s:Match('coplanClause', '\<\%(pre\|effect\|duration\|attempts\|variant\|given\|among\|choose\|threshold\|for\|case\|vars\|by\|can\|probabilities\|counts\|tasks\)\>' . s:name_follows)
call s:Match('coplanClause', '\%(\%(^\|[;{}]\)\s*\)\@<=\<pre\>')
call s:Match('coplanBlock', '\<\%(do\|parallel\|sequence\)\>' . s:name_follows)
syn keyword coplanImport import
syn keyword coplanLogical not and or
syn keyword coplanQuantifier forall exists
syn keyword coplanConditional when
syn keyword coplanBoolean true false

" Declarations and the names they introduce.
syn match coplanDeclaration '\<domain\ze\s' nextgroup=coplanNamespace skipwhite skipnl
syn match coplanDeclaration '\<\%(type\|kind\)\ze\s' nextgroup=coplanTypeName skipwhite skipnl
syn match coplanDeclaration '\<bn\ze\s' nextgroup=coplanTypeName skipwhite skipnl
syn match coplanDeclaration '\<\%(predicate\|state\|operator\|task\)\ze\s' nextgroup=coplanFunctionName skipwhite skipnl
syn match coplanDeclaration '\<agent\ze\s' nextgroup=coplanObjectName skipwhite skipnl
syn match coplanDeclaration '\<node\ze\s' nextgroup=coplanNodeName skipwhite skipnl
syn match coplanDeclaration '\<cpt\ze\s' nextgroup=coplanNetwork,coplanNodeRef skipwhite skipnl
syn match coplanDeclaration '\<method\ze\s' nextgroup=coplanMethodName skipwhite skipnl
syn match coplanDeclaration '\<problem\ze\s' nextgroup=coplanProblemName skipwhite skipnl
call s:Match('coplanNamespace', s:id, 'contained')
call s:Match('coplanTypeName', s:id, 'contained')
call s:Match('coplanFunctionName', s:id, 'contained')
call s:Match('coplanObjectName', s:id, 'contained')
call s:Match('coplanNodeName', s:id, 'contained nextgroup=coplanValues skipwhite skipnl')
call s:Match('coplanMethodName', s:id, 'contained nextgroup=coplanMethodFor skipwhite skipnl')
syn match coplanMethodFor '\<for\>' contained nextgroup=coplanTaskRef skipwhite skipnl
call s:Match('coplanTaskRef', s:id, 'contained nextgroup=coplanMethodArgs skipwhite skipnl')
syn region coplanMethodArgs matchgroup=coplanParen start='(' end=')' contained contains=coplanMethodParam,coplanDelimiter,@coplanComments
call s:Match('coplanMethodParam', s:id, 'contained')
call s:Match('coplanProblemName', s:id, 'contained nextgroup=coplanProblemFor skipwhite skipnl')
syn match coplanProblemFor '\<for\>' contained nextgroup=coplanNamespace skipwhite skipnl

" `object a, b : T;`
call s:Match('coplanDeclaration', '\<object\ze\s\+' . s:id, 'nextgroup=coplanObjectList skipwhite skipnl')
execute 'syn region coplanObjectList start=' . string(s:id) . ' end=''\ze[:;{}]'' contained contains=coplanObjectName,coplanDelimiter,@coplanComments'
" `case Value`, `among { ... }`, `node N { ... }`, `type T = { ... }`
syn match coplanClause '\<case\ze\s' nextgroup=coplanValue skipwhite skipnl
call s:Match('coplanValue', s:id, 'contained')
syn match coplanClause '\<among\>' nextgroup=coplanValues skipwhite skipnl
syn region coplanValues matchgroup=coplanBrace start='{' end='}' contained contains=coplanValue,coplanDelimiter,@coplanComments
" `by a, b` and `can op, op`
syn region coplanPerformers matchgroup=coplanClause start='\<by\>\%(\s*[(,):;=.]\)\@!' end='\ze[;{}]' contains=coplanPerformer,coplanDelimiter,@coplanComments
call s:Match('coplanPerformer', s:id, 'contained')
syn region coplanCapabilities matchgroup=coplanClause start='\<can\>\%(\s*[(,):;=.]\)\@!' end='\ze[;{}]' contains=coplanCapability,coplanDelimiter,@coplanComments
call s:Match('coplanCapability', s:id, 'contained')
" `given Node = term, ...` in a query, `given P, Q` among a node's parents.
syn region coplanGiven matchgroup=coplanClause start='\<given\>\%(\s*[(,):;=.]\)\@!' end='\ze\%([;{}]\|\<threshold\>\|\<among\>\)' contains=coplanGivenNode,coplanBinding,coplanDelimiter,@coplanComments
call s:Match('coplanGivenNode', s:id, 'contained')
syn region coplanBinding matchgroup=coplanOperator start='=\ze[^=]' end='\ze\%([,;{}]\|\<threshold\>\|\<among\>\)' contained contains=coplanArgs,coplanCall,coplanIdentifier,coplanNumber,coplanFloat,coplanString,coplanBoolean,coplanLogical,@coplanComments
syn region coplanArgs matchgroup=coplanParen start='(' end=')' contained contains=coplanArgs,coplanCall,coplanIdentifier,coplanNumber,coplanFloat,coplanString,coplanDelimiter,@coplanComments

" ---- Strings and comments (last: they win over everything that starts where they do) --------
syn region coplanString start='"' skip='\\\\\|\\"' end='"' end='$' oneline contains=coplanBadEscape,coplanEscape
syn match coplanBadEscape '\\.\=' contained
syn match coplanEscape '\\["\\nt]' contained

syn keyword coplanTodo TODO FIXME XXX NOTE contained
syn match coplanLineComment '//.*$' contains=coplanTodo,@Spell
syn match coplanDocComment '///\%(/\)\@!.*$' contains=coplanTodo,@Spell
syn region coplanBlockComment start='/\*' end='\*/' contains=coplanTodo,@Spell fold
syn cluster coplanComments contains=coplanLineComment,coplanDocComment,coplanBlockComment

syn sync ccomment coplanBlockComment minlines=50

hi def link coplanLineComment   Comment
hi def link coplanBlockComment  Comment
hi def link coplanDocComment    SpecialComment
hi def link coplanTodo          Todo
hi def link coplanString        String
hi def link coplanEscape        SpecialChar
hi def link coplanBadEscape     Error
hi def link coplanNumber        Number
hi def link coplanFloat         Float
hi def link coplanBoolean       Boolean
hi def link coplanImport        Include
hi def link coplanDeclaration   Structure
hi def link coplanClause        Keyword
hi def link coplanMethodFor     coplanClause
hi def link coplanProblemFor    coplanClause
hi def link coplanBlock         Statement
hi def link coplanLogical       Operator
hi def link coplanQuantifier    Repeat
hi def link coplanConditional   Conditional
hi def link coplanOperator      Operator
hi def link coplanColon         Operator
hi def link coplanKeyColon      Delimiter
hi def link coplanDelimiter     Delimiter
hi def link coplanAccessor      Delimiter
hi def link coplanNamespace     Identifier
hi def link coplanProblemName   Identifier
hi def link coplanTypeName      Type
hi def link coplanTypeRef       Type
hi def link coplanNetwork       Type
hi def link coplanFunctionName  Function
hi def link coplanMethodName    Function
hi def link coplanTaskRef       Function
hi def link coplanCall          Function
hi def link coplanCapability    Function
hi def link coplanObjectName    Constant
hi def link coplanValue         Constant
hi def link coplanNodeName      Identifier
hi def link coplanNodeRef       Identifier
hi def link coplanGivenNode     Identifier
hi def link coplanParam         Identifier
hi def link coplanMethodParam   Identifier
hi def link coplanPerformer     Identifier

delfunction s:Match
let b:current_syntax = 'coplan'

let &cpo = s:cpo_save
unlet s:cpo_save
