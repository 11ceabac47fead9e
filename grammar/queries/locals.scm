; Scopes, definitions and references.
;
; Definition captures carry the highlight of the name as their suffix
; (`@local.definition.variable.parameter`): Helix (25.07 and later) colours
; every reference that resolves to a definition with that suffix, so a
; parameter stays a parameter in the body, and a local that shadows a
; predefined name (`float3 T`) stops looking predefined. nvim-treesitter
; reads any `@local.definition.*` as a definition and the suffix as its kind.
;
; Functions and variables live in separate namespaces, so only identifiers
; in expression or assignment position are references; function names
; (definitions and calls) take no part.

(shader_definition) @local.scope
(function_definition) @local.scope

(parameter name: (identifier) @local.definition.variable.parameter)
(declaration name: (identifier) @local.definition.variable)

(_expression/identifier) @local.reference
(assignment_statement left: (identifier) @local.reference)
