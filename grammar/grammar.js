/**
 * tree-sitter grammar for the Stanford Real-Time Shading Language (RTSL).
 *
 * The language has no control flow: a body is straight-line declarations,
 * assignments, expression statements and returns. Precedence follows C.
 */

const PREC = {
  or: 1,
  and: 2,
  equality: 3,
  relational: 4,
  additive: 5,
  multiplicative: 6,
  unary: 7,
  postfix: 8,
};

module.exports = grammar({
  name: 'rtsl',

  extras: $ => [/\s/, $.comment],

  word: $ => $.identifier,

  // No grammar conflicts are declared: `surface shader` versus a `surface`
  // function, and a declaration versus a function definition at file scope,
  // are both decided by one token of look-ahead (`shader` / `(`).

  supertypes: $ => [$._expression, $._statement, $._item],

  rules: {
    source_file: $ => repeat($._item),

    _item: $ => choice(
      $.shader_definition,
      $.function_definition,
      $.declaration,
      $.include_directive,
      $.preproc_directive,
    ),

    // `#include "file.rtsl"` is the one supported directive.
    include_directive: $ => seq(
      field('directive', alias(/#[ \t]*include/, '#include')),
      field('path', $.string_literal),
    ),

    // Every other directive parses so that the checker can report it once
    // and go on with the rest of the file.
    preproc_directive: $ => seq(
      field('directive', $.directive_name),
      optional(field('argument', $.directive_argument)),
    ),
    // Same lexical precedence as the `#include` token on purpose: with a lower
    // one the shorter `#include` would win over `#includes`; at equal
    // precedence the longer match wins, and on a tie (`#include` itself) the
    // token defined first, `#include`, does.
    directive_name: _ => token(/#[ \t]*[A-Za-z_][A-Za-z0-9_]*/),
    // The rest of the line, from the blank after the name (which it keeps:
    // an immediate token cannot skip it) to the last non-blank character, so
    // that `#endif   ` has no argument and a CRLF line's `\r` stays out.
    directive_argument: _ => token.immediate(/[ \t]+[^ \t\r\n]([^\r\n]*[^ \t\r\n])?/),

    string_literal: _ => token(seq('"', /[^"\n]*/, '"')),

    shader_definition: $ => seq(
      field('kind', $.shader_kind),
      'shader',
      field('return_type', $.type),
      field('name', $.identifier),
      field('parameters', $.parameter_list),
      field('body', $.block),
    ),
    shader_kind: _ => choice('surface', 'light', 'deformation'),

    function_definition: $ => seq(
      optional(field('context', $.function_context)),
      field('return_type', $.type),
      field('name', $.identifier),
      field('parameters', $.parameter_list),
      field('body', $.block),
    ),
    function_context: _ => choice('surface', 'light'),

    parameter_list: $ => seq(
      '(',
      optional(seq(
        $.parameter,
        repeat(seq(',', $.parameter)),
      )),
      ')',
    ),
    parameter: $ => seq(
      repeat(field('modifier', $._modifier)),
      field('type', $.type),
      field('name', $.identifier),
    ),

    _modifier: $ => choice($.frequency_modifier, $.perlight_modifier),
    frequency_modifier: _ => choice(
      'constant',
      seq('primitive', 'group'),
      'vertex',
      'fragment',
    ),
    perlight_modifier: _ => 'perlight',

    type: _ => choice(
      'float', 'float1', 'float2', 'float3', 'float4', 'bool',
      'matrix3', 'matrix4', 'texref', 'clampf', 'clampf3', 'clampf4',
    ),

    block: $ => seq('{', repeat($._statement), '}'),

    _statement: $ => choice(
      $.declaration,
      $.assignment_statement,
      $.expression_statement,
      $.return_statement,
      $.unsupported_statement,
    ),

    // Control flow RTSL does not have, parsed whole so that it is one
    // diagnostic (`syntax-unsupported-statement`) and the statements after
    // it are checked as usual.
    unsupported_statement: $ => choice(
      prec.right(seq(
        field('keyword', 'if'),
        $.parenthesized_expression,
        $._unsupported_body,
        optional(seq('else', $._unsupported_body)),
      )),
      seq(field('keyword', 'while'), $.parenthesized_expression, $._unsupported_body),
      seq(
        field('keyword', 'for'),
        '(',
        repeat(choice($._expression, $.type, '=', ';')),
        ')',
        $._unsupported_body,
      ),
    ),
    // Not an expression statement: `{` would be a block or a constructor.
    _unsupported_body: $ => choice(
      $.block,
      $.declaration,
      $.assignment_statement,
      $.return_statement,
      $.unsupported_statement,
    ),

    declaration: $ => seq(
      repeat(field('modifier', $._modifier)),
      field('type', $.type),
      field('name', $.identifier),
      optional(seq('=', field('value', $._expression))),
      ';',
    ),

    assignment_statement: $ => seq(
      field('left', $.identifier),
      '=',
      field('right', $._expression),
      ';',
    ),

    expression_statement: $ => seq(field('expression', $._expression), ';'),

    return_statement: $ => seq(
      'return',
      optional(field('value', $._expression)),
      ';',
    ),

    _expression: $ => choice(
      $.identifier,
      $.number_literal,
      $.boolean_literal,
      $.call_expression,
      $.index_expression,
      $.parenthesized_expression,
      $.constructor_expression,
      $.unary_expression,
      $.binary_expression,
    ),

    call_expression: $ => prec(PREC.postfix, seq(
      field('function', $.identifier),
      field('arguments', $.argument_list),
    )),
    argument_list: $ => seq(
      '(',
      optional(seq($._expression, repeat(seq(',', $._expression)))),
      ')',
    ),

    index_expression: $ => prec(PREC.postfix, seq(
      field('value', $._expression),
      '[',
      field('index', $._expression),
      ']',
    )),

    parenthesized_expression: $ => seq('(', field('expression', $._expression), ')'),

    // `{a, b, c}`: components concatenate; nested lists are matrix rows.
    constructor_expression: $ => seq(
      '{',
      optional(seq(
        field('element', $._expression),
        repeat(seq(',', field('element', $._expression))),
        optional(','),
      )),
      '}',
    ),

    unary_expression: $ => prec(PREC.unary, seq(
      field('operator', choice('-', '!')),
      field('operand', $._expression),
    )),

    binary_expression: $ => {
      const table = [
        [PREC.or, '||'],
        [PREC.and, '&&'],
        [PREC.equality, choice('==', '!=')],
        [PREC.relational, choice('<', '<=', '>', '>=')],
        [PREC.additive, choice('+', '-')],
        [PREC.multiplicative, choice('*', '/')],
      ];
      return choice(...table.map(([p, op]) => prec.left(p, seq(
        field('left', $._expression),
        field('operator', op),
        field('right', $._expression),
      ))));
    },

    identifier: _ => /[A-Za-z_][A-Za-z0-9_]*/,

    number_literal: _ => token(choice(
      /\d+\.?\d*([eE][+-]?\d+)?/,
      /\.\d+([eE][+-]?\d+)?/,
    )),

    boolean_literal: _ => choice('true', 'false'),

    comment: _ => token(choice(
      seq('//', /[^\n]*/),
      seq('/*', /[^*]*\*+([^/*][^*]*\*+)*/, '/'),
    )),
  },
});
