; Indentation. Each node carries the Neovim capture (@indent.begin,
; @indent.branch, @indent.end) and the Helix one (@indent, @outdent); each
; editor ignores the other's names. No predicates or #set! properties: Helix
; rejects ones it does not know.
[
  (block)
  (parameter_list)
  (argument_list)
  (constructor_expression)
] @indent.begin @indent

[ "}" ")" ] @indent.branch @indent.end @outdent
