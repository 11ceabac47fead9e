; Syntax highlighting for RTSL. Capture names follow the shared
; Neovim/Helix conventions; more specific names fall back to their prefix.

(comment) @comment

(include_directive directive: _ @keyword.directive)
(preproc_directive directive: (directive_name) @keyword.directive)
(directive_argument) @string.special
(string_literal) @string

; Frequencies have their own capture so themes can colour where code runs.
(frequency_modifier) @keyword.modifier.frequency
(perlight_modifier) @keyword.modifier.perlight

(shader_kind) @keyword.type
(function_context) @keyword.type
"shader" @keyword.type
"return" @keyword.return

(type) @type.builtin

(boolean_literal) @boolean
(number_literal) @number

(shader_definition name: (identifier) @function)
(function_definition name: (identifier) @function)
(call_expression function: (identifier) @function.call)

((identifier) @variable.builtin
  (#match? @variable.builtin "^(__[A-Za-z0-9_]+|P|Pobj|N|B|T|E|L|H|Sdist|Cl|Ca)$"))

(parameter name: (identifier) @variable.parameter)
(identifier) @variable

[
  "=" "+" "-" "*" "/" "<" "<=" ">" ">=" "==" "!=" "&&" "||" "!"
] @operator

[ "(" ")" "[" "]" "{" "}" ] @punctuation.bracket
[ "," ";" ] @punctuation.delimiter
