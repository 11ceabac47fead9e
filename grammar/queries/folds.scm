; Foldable regions (Neovim's @fold; a one-line match folds nothing).
[
  (block)
  (parameter_list)
  (argument_list)
  (constructor_expression)
  (comment)
] @fold
