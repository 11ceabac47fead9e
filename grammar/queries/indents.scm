; Indentation: Neovim (@indent.begin / @indent.end / @indent.branch) and
; Helix (@indent / @outdent) read the same captures.
[
  (block)
  (parameter_list)
  (argument_list)
  (constructor_expression)
] @indent.begin @indent

[ "}" ")" ] @indent.branch @indent.end @outdent
