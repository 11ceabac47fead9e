; Foldable regions.
[
  (block)
  (parameter_list)
  (constructor_expression)
  (comment)
] @fold
