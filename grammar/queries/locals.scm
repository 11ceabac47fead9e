; Scopes, definitions and references (nvim-treesitter and Helix conventions).

(shader_definition) @local.scope
(function_definition) @local.scope

(parameter name: (identifier) @local.definition.parameter)
(declaration name: (identifier) @local.definition.var)

(identifier) @local.reference
