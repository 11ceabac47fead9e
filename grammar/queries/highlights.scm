; Syntax highlighting for RTSL.
;
; Capture names follow the nvim-treesitter conventions, which Zed and Helix
; share for everything used here except two: Helix themes colour numbers as
; `constant.numeric` and booleans as `constant.builtin.boolean` (a Helix
; runtime copy of this file should rename those two captures). Longer names
; fall back to their prefix everywhere (`@keyword.modifier.frequency` is a
; `@keyword.modifier`, then a `@keyword`).
;
; Precedence: Neovim, Zed, Helix since 25.07 and the tree-sitter CLI let the
; LAST pattern that captures a node win; Helix before 25.07 let the FIRST one
; win. No two patterns below capture the same node (the catch-all
; `@variable` and `@function.call` patterns exclude, with negated
; predicates, exactly the names that the `.builtin` patterns take), so the
; order of this file does not matter and every editor gives the same colours.
;
; Predicates are limited to `#any-of?`, `#match?` and their negations, with
; regular expressions that mean the same in Vim's regex dialect (Neovim) and
; in Rust's (Helix, Zed): `^__` only. No `#set!`/`#is-not?`: Helix rejects
; unknown predicates and would drop the whole file.

; Variables ------------------------------------------------------------------

; `_expression/identifier` is an identifier used as an expression, as opposed
; to one that names a function, a parameter or a declaration.
(
  [
    (_expression/identifier) @variable
    (assignment_statement left: (identifier) @variable)
  ]
  (#not-match? @variable "^__")
  (#not-any-of? @variable "P" "Pobj" "N" "B" "T" "E" "L" "H" "Sdist" "Cl" "Ca"))

; Predefined variables: every `__name`, and the lighting context.
(
  [
    (_expression/identifier) @variable.builtin
    (assignment_statement left: (identifier) @variable.builtin)
  ]
  (#match? @variable.builtin "^__"))

(
  [
    (_expression/identifier) @variable.builtin
    (assignment_statement left: (identifier) @variable.builtin)
  ]
  (#any-of? @variable.builtin "P" "Pobj" "N" "B" "T" "E" "L" "H" "Sdist" "Cl" "Ca"))

(declaration name: (identifier) @variable)

(parameter name: (identifier) @variable.parameter)

; Functions ------------------------------------------------------------------

(shader_definition name: (identifier) @function)
(function_definition name: (identifier) @function)

(call_expression
  function: (identifier) @function.call
  (#not-any-of? @function.call
    "abs" "affine" "alpha" "clamp" "clamp01" "cos" "cross" "ddx" "ddy"
    "distance" "dot" "exp2" "floor" "frac" "integrate" "invert" "length"
    "lerp" "log2" "max" "min" "normalize" "pow" "rcp" "rgb" "rsqrt" "select"
    "sin" "sqrt" "texture" "texture3d" "texturecube" "transpose"
    "xyz_screen"))

(call_expression
  function: (identifier) @function.builtin
  (#any-of? @function.builtin
    "abs" "affine" "alpha" "clamp" "clamp01" "cos" "cross" "ddx" "ddy"
    "distance" "dot" "exp2" "floor" "frac" "integrate" "invert" "length"
    "lerp" "log2" "max" "min" "normalize" "pow" "rcp" "rgb" "rsqrt" "select"
    "sin" "sqrt" "texture" "texture3d" "texturecube" "transpose"
    "xyz_screen"))

; Keywords -------------------------------------------------------------------

; Frequencies have their own captures so themes can colour where code runs.
(frequency_modifier) @keyword.modifier.frequency
(perlight_modifier) @keyword.modifier.perlight

; `surface shader`, `light shader`, `deformation shader`, and the `surface` /
; `light` context of a function: words that introduce a function.
(shader_kind) @keyword.function
"shader" @keyword.function
(function_context) @keyword.function

"return" @keyword.return

; Control flow RTSL does not have (reported, but coloured as what it is).
["if" "else"] @keyword.conditional
["while" "for"] @keyword.repeat

(type) @type.builtin

; Preprocessor ---------------------------------------------------------------

(include_directive directive: _ @keyword.directive)
(include_directive path: (string_literal) @string.special.path)
(preproc_directive directive: (directive_name) @keyword.directive)
(directive_argument) @string.special

; Literals -------------------------------------------------------------------

(boolean_literal) @boolean
(number_literal) @number

(comment) @comment

; Punctuation ----------------------------------------------------------------

[
  "=" "+" "-" "*" "/" "<" "<=" ">" ">=" "==" "!=" "&&" "||" "!"
] @operator

[ "(" ")" "[" "]" "{" "}" ] @punctuation.bracket
[ "," ";" ] @punctuation.delimiter
