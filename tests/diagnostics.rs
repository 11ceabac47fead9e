//! One negative test per diagnostic code: for each case the complete list of
//! diagnostics (code, primary span, exact message), so that a cascade of
//! follow-up diagnostics fails the test, plus the key secondary labels and
//! fixes. Also: every code has a case, a broken statement does not hide
//! later diagnostics, and syntax messages never show parser internals.

use std::collections::BTreeSet;
use std::path::Path;

use rtsl_compiler::{analyze, analyze_str, Analysis, Code, Diagnostic, MemoryLoader, Options, Span};

/// Where a case's text comes from.
enum Src {
    /// One file, analysed with [`analyze_str`].
    Text(&'static str),
    /// In-memory files; the first is the root.
    Files(&'static [(&'static str, &'static str)]),
    /// Generated in-memory files; the first is the root.
    Gen(fn() -> Vec<(String, String)>),
    /// One file, analysed and then lowered with the default light (the
    /// diagnostics of `rtsl build`).
    Build(&'static str),
    /// One file and `--light` specs (binding diagnostics).
    Bind(&'static str, &'static [&'static str]),
    /// One file and a `--deformation` name.
    BindDeformation(&'static str, &'static str),
    /// One file, lowered with the default light and costed on a profile.
    Cost(&'static str, &'static str),
    /// One file checked against a budget on the default profile.
    Budget(&'static str, &'static str),
    /// One file through everything `rtsl check` runs: analysis, then each
    /// surface shader compiled under the default configuration.
    Check(&'static str),
    /// A file of the repository read as `rtsl check` reads it: includes only
    /// inside its directory.
    Project(&'static str),
    /// One file lowered with the default light, its f16 hazards (what
    /// `rtsl tune`'s f16 variant asks for).
    F16(&'static str),
    /// One file lowered with the default light and built for an assembly
    /// target (`arb`, `nv30`): the diagnostic of `rtsl build` when it fails.
    Target(&'static str, &'static str),
}

/// One expected diagnostic. Spans are `line:col-line:col`, 1-based, with
/// `file:` in front when the file is not the root.
struct Expect {
    code: Code,
    at: &'static str,
    message: &'static str,
    /// Secondary labels that must be present: (span, message).
    secondary: &'static [(&'static str, &'static str)],
    /// Fix edits that must be present: (span, replacement).
    fixes: &'static [(&'static str, &'static str)],
    /// Substrings that must appear in some note.
    notes: &'static [&'static str],
}

const fn d(code: Code, at: &'static str, message: &'static str) -> Expect {
    Expect { code, at, message, secondary: &[], fixes: &[], notes: &[] }
}

struct Case {
    /// The code this case is for.
    code: Code,
    src: Src,
    /// Every diagnostic of the source, in order.
    expect: &'static [Expect],
}

/// A surface shader with one light shader, for the binding cases.
const LIT: &str = "light shader float4 lamp(float4 color) { return color; }
surface shader float4 lit(float4 albedo) { return albedo * integrate(Cl); }
";

static CASES: &[Case] = &[
    // ---- syntax ----------------------------------------------------------
    Case {
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 tint(float4 c) {
    float4 k = c % 2;
    return k;
}
",
        ),
        expect: &[d(Code::SyntaxError, "2:18-2:21", "unexpected `% 2` in declaration")],
    },
    Case {
        // A trailing comma: the list of what may follow names tokens only
        // (no grammar rule such as `parameter_list_repeat1`) and not the
        // unexpected token itself.
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 tint(float4 c,) {
    return c;
}
",
        ),
        expect: &[d(Code::SyntaxError, "1:36-1:37", "unexpected `,` in parameter list; expected `)`")],
    },
    Case {
        // A misspelt type in a declaration is named as such, with a fix,
        // and the variable still exists: no "cannot find `n`" later.
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 shade() {
    flot3 n = normalize(N);
    return {n, 1};
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:5-2:10", "float3")],
            ..d(Code::SyntaxError, "2:5-2:10", "unknown type `flot3`")
        }],
    },
    Case {
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 shade(float4 base, flot3 dir) {
    float d = max(dot(N, dir), 0);
    return base * d;
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:42-1:47", "float3")],
            ..d(Code::SyntaxError, "1:42-1:47", "unknown type `flot3`")
        }],
    },
    Case {
        // `if` does not exist: one statement, skipped; `c` read only inside
        // it is not also unused, and the rest of the body is checked.
        code: Code::SyntaxUnsupportedStatement,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    if (c[0] > 0.5) { return c; }
    return {0, 0, 0, 1};
}
",
        ),
        expect: &[Expect {
            notes: &["select(condition, a, b)"],
            ..d(Code::SyntaxUnsupportedStatement, "2:5-2:7", "RTSL has no `if` statement")
        }],
    },
    Case {
        // The rest of the file is a comment: one error, at the `/*`.
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c * 2; /* scale
    return k;
}
",
        ),
        expect: &[d(Code::SyntaxError, "2:23-2:25", "unterminated comment: this `/*` has no closing `*/`")],
    },
    Case {
        // The stray `3;` left by the broken declaration is not reported as
        // a statement without effect.
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float = 3;
    return c;
}
",
        ),
        expect: &[d(Code::SyntaxError, "2:5-2:12", "unexpected `float =` in block")],
    },
    Case {
        // The initialiser is incomplete: its type is not checked.
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float x = c[;
    return c * x;
}
",
        ),
        expect: &[d(Code::SyntaxError, "2:16-2:17", "unexpected `[` in declaration")],
    },
    Case {
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    flot3 n;
    n = normalize(N);
    return {n, 1};
}
",
        ),
        expect: &[d(Code::SyntaxError, "2:5-2:10", "unknown type `flot3`")],
    },
    Case {
        // An initialiser lost to a syntax error still counts as a value: no
        // "read before it is given a value" for `k`.
        code: Code::SyntaxError,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = \"red\";
    return k;
}
",
        ),
        expect: &[d(Code::SyntaxError, "2:14-2:21", "unexpected `= \"red\"` in declaration")],
    },
    Case {
        code: Code::SyntaxMissing,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c * 2
    return k;
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:21-2:21", ";")],
            ..d(Code::SyntaxMissing, "2:21-2:21", "expected `;` after declaration")
        }],
    },
    Case {
        code: Code::SyntaxMissing,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float x = 1 +;
    return c * x;
}
",
        ),
        expect: &[d(Code::SyntaxMissing, "2:18-2:18", "expected an expression after `+`")],
    },
    Case {
        code: Code::SyntaxMissing,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float d = max(dot(N, E), 0;
    return c * d;
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:31-2:31", ")")],
            ..d(Code::SyntaxMissing, "2:31-2:31", "expected `)` to close the argument list")
        }],
    },
    Case {
        code: Code::SyntaxMissing,
        src: Src::Text(
            "float4 mix2(float4 a float4 b) {
    return (a + b) / 2;
}
surface shader float4 shade(float4 c) {
    return mix2(c, Ca);
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:21-1:21", ",")],
            ..d(Code::SyntaxMissing, "1:21-1:21", "expected `,` between parameters")
        }],
    },
    Case {
        code: Code::SyntaxMissing,
        src: Src::Text(
            "surface shader shade(float4 c) {
    return c;
}
",
        ),
        expect: &[d(Code::SyntaxMissing, "1:15-1:15", "expected a type in shader definition")],
    },
    Case {
        code: Code::SyntaxUnsupportedDirective,
        src: Src::Text(
            "#define SCALE 2
surface shader float4 shade(float4 c) {
    return c * 2;
}
",
        ),
        expect: &[Expect {
            notes: &["only `#include \"file.rtsl\"` is supported"],
            ..d(Code::SyntaxUnsupportedDirective, "1:1-1:16", "unsupported preprocessor directive `#define`")
        }],
    },
    // ---- includes ----------------------------------------------------------
    Case {
        // `diffuse` would come from the missing file: not also reported.
        code: Code::IncludeNotFound,
        src: Src::Files(&[(
            "main.rtsl",
            "#include \"shading.rtsl\"
surface shader float4 shade(float4 c) {
    return c * integrate(Cl * diffuse(N, L));
}
",
        )]),
        expect: &[Expect {
            notes: &["searched: .", "-I DIR", "undefined names are not reported"],
            ..d(Code::IncludeNotFound, "1:1-1:24", "cannot find included file `shading.rtsl`")
        }],
    },
    Case {
        code: Code::IncludeCycle,
        src: Src::Files(&[
            (
                "main.rtsl",
                "#include \"lib.rtsl\"
surface shader float4 shade(float4 c) {
    return c * gain;
}
",
            ),
            (
                "lib.rtsl",
                "#include \"main.rtsl\"
constant float gain = 2;
",
            ),
        ]),
        expect: &[Expect {
            notes: &["cycle: main.rtsl -> lib.rtsl -> main.rtsl"],
            ..d(Code::IncludeCycle, "lib.rtsl:1:1-1:21", "`main.rtsl` is already being included: include cycle")
        }],
    },
    Case {
        code: Code::LimitIncludeDepth,
        src: Src::Gen(include_chain),
        expect: &[d(Code::LimitIncludeDepth, "inc31.rtsl:1:1-1:22", "includes nested more than 32 deep")],
    },
    // ---- limits ------------------------------------------------------------
    Case {
        code: Code::LimitFileSize,
        src: Src::Gen(huge_file),
        expect: &[d(Code::LimitFileSize, "1:1-1:1", "file is 4194305 bytes; the limit is 4194304 bytes")],
    },
    Case {
        code: Code::LimitNesting,
        src: Src::Gen(deep_parens),
        expect: &[d(Code::LimitNesting, "2:272-2:273", "expression nested more than 256 levels deep")],
    },
    Case {
        code: Code::LimitInlineSize,
        src: Src::Gen(call_fan_out),
        expect: &[d(
            Code::LimitInlineSize,
            "13:15-13:24",
            "inlining this shader's calls produces more than 200000 expression nodes",
        )],
    },
    // ---- names -------------------------------------------------------------
    Case {
        code: Code::NameUndefined,
        src: Src::Text(
            "surface shader float4 lightmodel(float4 kd) {
    float4 c = integrate(C1 * max(dot(N, L), 0));
    return kd * c;
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:26-2:28", "Cl"), ("2:26-2:28", "Ca")],
            ..d(Code::NameUndefined, "2:26-2:28", "cannot find `C1` in this scope")
        }],
    },
    Case {
        code: Code::NameUndefined,
        src: Src::Text(
            "surface shader float4 flame(float4 edgecolor, float edgedensity) {
    float a = ledgedensity * 2;
    return edgecolor * a;
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:15-2:27", "edgedensity")],
            ..d(Code::NameUndefined, "2:15-2:27", "cannot find `ledgedensity` in this scope")
        }],
    },
    Case {
        code: Code::NameUndefinedFunction,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float3 n = normalise(N);
    return c * dot(n, E);
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:16-2:25", "normalize")],
            ..d(Code::NameUndefinedFunction, "2:16-2:25", "cannot find function `normalise`")
        }],
    },
    Case {
        // An `if` without braces is one statement too.
        code: Code::SyntaxUnsupportedStatement,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c;
    if (c[0] > 0.5) k = c * 2;
    return k;
}
",
        ),
        expect: &[Expect {
            notes: &["select(condition, a, b)"],
            ..d(Code::SyntaxUnsupportedStatement, "3:5-3:7", "RTSL has no `if` statement")
        }],
    },
    Case {
        code: Code::NameUsedBeforeDeclaration,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c * scale;
    float scale = 2;
    return k;
}
",
        ),
        expect: &[Expect {
            secondary: &[("3:11-3:16", "declared later here")],
            ..d(Code::NameUsedBeforeDeclaration, "2:20-2:25", "`scale` is used before its declaration")
        }],
    },
    Case {
        code: Code::NameNotInContext,
        src: Src::Text(
            "float diffuse() {
    return max(dot(N, L), 0);
}
surface shader float4 shade(float4 c) {
    return c * integrate(Cl * diffuse());
}
",
        ),
        expect: &[
            Expect {
                fixes: &[("1:1-1:1", "surface ")],
                ..d(Code::NameNotInContext, "2:20-2:21", "predefined variable `N` is not available in a function")
            },
            d(Code::NameNotInContext, "2:23-2:24", "predefined variable `L` is not available in a function"),
        ],
    },
    Case {
        code: Code::NameRedefined,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c * 2;
    float4 k = c * 3;
    return k;
}
",
        ),
        expect: &[Expect {
            secondary: &[("2:12-2:13", "first declaration")],
            ..d(Code::NameRedefined, "3:12-3:13", "`k` is already declared as a variable of this function")
        }],
    },
    Case {
        code: Code::NameRedefined,
        src: Src::Text(
            "surface shader float4 shade(float4 c, float s) {
    float s = 2;
    return c * s;
}
",
        ),
        expect: &[Expect {
            secondary: &[("1:45-1:46", "first declaration")],
            ..d(Code::NameRedefined, "2:11-2:12", "`s` is already declared as a parameter of this function")
        }],
    },
    Case {
        code: Code::NameRedefined,
        src: Src::Text(
            "float4 scale(float4 c, float c) {
    return c * 2;
}
surface shader float4 shade(float4 c) {
    return scale(c, 2);
}
",
        ),
        expect: &[Expect {
            secondary: &[("1:21-1:22", "first declaration")],
            ..d(Code::NameRedefined, "1:30-1:31", "parameter `c` is declared twice")
        }],
    },
    Case {
        code: Code::NameDuplicateFunction,
        src: Src::Text(
            "float gain(float x) { return x * 2; }
float gain(float y) { return y * 3; }
surface shader float4 shade(float4 c) {
    return c * gain(1);
}
",
        ),
        expect: &[Expect {
            secondary: &[("1:7-1:11", "first definition")],
            ..d(
                Code::NameDuplicateFunction,
                "2:7-2:11",
                "`gain(float) -> float` is defined twice with the same parameter types",
            )
        }],
    },
    Case {
        code: Code::NameRecursion,
        src: Src::Text(
            "float turbulence(float x) { return x + octave(x * 2); }
float octave(float x) { return turbulence(x) / 2; }
surface shader float4 shade(float4 c) {
    return c * turbulence(c[0]);
}
",
        ),
        expect: &[Expect {
            notes: &["call cycle: turbulence -> octave -> turbulence"],
            ..d(Code::NameRecursion, "2:32-2:45", "`turbulence` calls itself")
        }],
    },
    Case {
        code: Code::NameUninitialized,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k;
    float4 r = c * k;
    return r;
}
",
        ),
        expect: &[Expect {
            secondary: &[("2:12-2:13", "declared without a value here")],
            ..d(Code::NameUninitialized, "3:20-3:21", "`k` is read before it is given a value")
        }],
    },
    Case {
        code: Code::NameAssignReadonly,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    N = normalize(N);
    return c * dot(N, E);
}
",
        ),
        expect: &[Expect {
            notes: &["fragment float3 n = N; n = normalize(n);"],
            ..d(Code::NameAssignReadonly, "2:5-2:6", "cannot assign to predefined variable `N`")
        }],
    },
    Case {
        code: Code::NameAssignReadonly,
        src: Src::Text(
            "constant float gain = 2;
surface shader float4 shade(float4 c) {
    gain = 3;
    return c * gain;
}
",
        ),
        expect: &[d(Code::NameAssignReadonly, "3:5-3:9", "cannot assign to file-scope constant `gain`")],
    },
    // ---- types -------------------------------------------------------------
    Case {
        code: Code::TypeMismatch,
        src: Src::Text(
            "surface shader float4 shade(texref t, float4 uv) {
    float3 c = texture(t, uv);
    return {c, 1};
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:16-2:30", "rgb(texture(t, uv))")],
            ..d(Code::TypeMismatch, "2:16-2:30", "mismatched types: expected `float3`, found `float4`")
        }],
    },
    Case {
        code: Code::TypeMismatch,
        src: Src::Text(
            "surface shader float4 shade() {
    float d = dot(N, E);
    return d;
}
",
        ),
        expect: &[Expect {
            fixes: &[("3:12-3:13", "{d, d, d, d}")],
            ..d(Code::TypeMismatch, "3:12-3:13", "mismatched types: expected `float4`, found `float`")
        }],
    },
    Case {
        code: Code::TypeMismatch,
        src: Src::Text(
            "surface shader float4 shade() {
    return;
}
",
        ),
        expect: &[d(Code::TypeMismatch, "2:5-2:12", "`return` without a value in a surface shader returning `float4`")],
    },
    Case {
        code: Code::TypeOperator,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 p = __modelview * N;
    return c * p;
}
",
        ),
        expect: &[Expect {
            secondary: &[("2:16-2:27", "`matrix4`"), ("2:30-2:31", "`float3`")],
            notes: &["write `{v, 1}` for a point or `{v, 0}` for a direction"],
            ..d(Code::TypeOperator, "2:16-2:31", "cannot apply `*` to `matrix4` and `float3`")
        }],
    },
    Case {
        code: Code::TypeArity,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float d = dot(N);
    return c * d;
}
",
        ),
        expect: &[Expect {
            notes: &["dot(floatN, floatN) -> float (built-in)"],
            ..d(Code::TypeArity, "2:15-2:21", "`dot` takes 2 argument(s), but 1 was given")
        }],
    },
    Case {
        code: Code::TypeNoOverload,
        src: Src::Text(
            "surface shader float4 shade(float4 c, texref t) {
    float4 k = max(c, t);
    return k;
}
",
        ),
        expect: &[d(Code::TypeNoOverload, "2:16-2:25", "no overload of `max` accepts (float4, texref)")],
    },
    Case {
        code: Code::TypeIndexBase,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float d = dot(N, E);
    float x = d[0];
    return c * x;
}
",
        ),
        expect: &[d(Code::TypeIndexBase, "3:15-3:16", "`float` has no components to index")],
    },
    Case {
        code: Code::TypeIndexRange,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float z = N[3];
    return c * z;
}
",
        ),
        expect: &[d(Code::TypeIndexRange, "2:17-2:18", "component index 3 is out of range for `float3`")],
    },
    Case {
        code: Code::TypeIndexNotIntegral,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float y = c[1.5];
    return c * y;
}
",
        ),
        expect: &[d(Code::TypeIndexNotIntegral, "2:17-2:20", "component index `1.5` is not a whole number")],
    },
    Case {
        code: Code::TypeIndexUnknown,
        src: Src::Check(
            "surface shader float4 shade(float4 c, constant float k) {
    float y = c[k];
    return c * y;
}
",
        ),
        expect: &[Expect {
            notes: &["a `constant` shader parameter is set per draw"],
            ..d(Code::TypeIndexUnknown, "2:17-2:18", "component index is not known when the shader is compiled")
        }],
    },
    // A texture cannot be chosen at run time, directly or through a function.
    Case {
        code: Code::TypeNoOverload,
        src: Src::Text(
            "texref pick(bool c, texref a, texref b) { return select(c, a, b); }
surface shader float4 shade(float4 uv, texref t1, texref t2, primitive group float k) {
    texref w = select(k > 0.5, t1, t2);
    return texture(w, {uv[0], uv[1]});
}
",
        ),
        expect: &[
            Expect {
                notes: &["a texture cannot be chosen at run time"],
                ..d(Code::TypeNoOverload, "1:50-1:65", "no overload of `select` accepts (bool, texref, texref)")
            },
            Expect {
                notes: &["select between the lookups, `select(c, texture(a, uv), texture(b, uv))`"],
                ..d(Code::TypeNoOverload, "3:16-3:39", "no overload of `select` accepts (bool, texref, texref)")
            },
        ],
    },
    // `integrate` sums numbers: a perlight bool is a type error.
    Case {
        code: Code::TypeNoOverload,
        src: Src::Text(
            "surface shader float4 shade(float4 uv) {
    perlight bool lit = dot(N, L) > 0;
    bool any = integrate(lit);
    return select(any, uv, {0, 0, 0, 1});
}
",
        ),
        expect: &[Expect {
            notes: &["integrate(N) -> N (built-in)", "booleans cannot be summed"],
            ..d(Code::TypeNoOverload, "3:16-3:30", "no overload of `integrate` accepts (bool)")
        }],
    },
    Case {
        code: Code::TargetUnsupported,
        src: Src::Target(
            "surface shader float4 shade(float4 uv) {
    vertex float w = sin(uv[0]);
    return {w, w, w, 1};
}
",
            "nv30",
        ),
        expect: &[Expect {
            secondary: &[],
            notes: &["build for `wgsl` or `glsl`"],
            ..d(Code::TargetUnsupported, "2:22-2:32", "the `nv30` target cannot express shade (vertex program, NV30)")
        }],
    },
    Case {
        code: Code::LiteralOverflow,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    return c * 1e39 - c * -1e400 + c * 3e38;
}
",
        ),
        expect: &[
            Expect {
                secondary: &[],
                ..d(Code::LiteralOverflow, "2:16-2:20", "`1e39` is beyond the range of a 32-bit float")
            },
            d(Code::LiteralOverflow, "2:28-2:33", "`1e400` is beyond the range of a 32-bit float"),
        ],
    },
    Case {
        code: Code::IncludeOutsideProject,
        src: Src::Project("tests/fixtures/outside/project/shader.rtsl"),
        expect: &[
            Expect {
                notes: &["`--allow-include-anywhere`"],
                ..d(
                    Code::IncludeOutsideProject,
                    "1:1-1:26",
                    "`../secret.rtsl` is not read: it is outside the project (<root>/tests/fixtures/outside/project)",
                )
            },
            d(
                Code::IncludeOutsideProject,
                "2:1-2:23",
                "`/etc/passwd` is not read: it is outside the project (<root>/tests/fixtures/outside/project)",
            ),
        ],
    },
    // One mistake, one report: an undefined argument leaves the built-in's
    // result unknown, not `float` (which was then a type mismatch too).
    Case {
        code: Code::NameUndefined,
        src: Src::Text(
            "surface shader float4 shade(float4 uv) {
    float3 e = normalize(-nope);
    float4 m = max(nope4, 0);
    return {e, 1} + m + uv;
}
",
        ),
        expect: &[
            Expect { notes: &[], ..d(Code::NameUndefined, "2:27-2:31", "cannot find `nope` in this scope") },
            Expect { notes: &[], ..d(Code::NameUndefined, "3:20-3:25", "cannot find `nope4` in this scope") },
        ],
    },
    // An unreachable declaration is unreachable, not also unused.
    Case {
        code: Code::StmtUnreachable,
        src: Src::Text(
            "surface shader float4 shade(float4 uv) {
    return uv;
    float z = 1;
}
",
        ),
        expect: &[d(Code::StmtUnreachable, "3:5-3:17", "unreachable code after `return`")],
    },
    // Control flow is one statement, skipped: what follows is still checked.
    Case {
        code: Code::SyntaxUnsupportedStatement,
        src: Src::Text(
            "surface shader float4 shade(float4 uv) {
    float a = uv[0];
    if (a > 0) { a = 2; } else { a = 3; }
    float b = nope;
    while (a < 1) a = a + 1;
    return {a, b, 0, 1};
}
",
        ),
        expect: &[
            Expect {
                notes: &["`select(condition, a, b)`"],
                ..d(Code::SyntaxUnsupportedStatement, "3:5-3:7", "RTSL has no `if` statement")
            },
            d(Code::NameUndefined, "4:15-4:19", "cannot find `nope` in this scope"),
            d(Code::SyntaxUnsupportedStatement, "5:5-5:10", "RTSL has no `while` statement"),
        ],
    },
    // A misplaced `perlight` is reported, then ignored (no perlight escape
    // follows); a keyword used as a name is not also unused.
    Case {
        code: Code::ModifierPerlightContext,
        src: Src::Text(
            "float f(perlight float x) { return x; }
surface shader float4 shade(float4 uv) {
    float light = 1;
    return uv * f(1);
}
",
        ),
        expect: &[
            d(Code::ModifierPerlightContext, "1:9-1:17", "`perlight` in a function"),
            d(Code::SyntaxError, "3:11-3:16", "`light` is a keyword and cannot be used as a name"),
        ],
    },
    // Found only once calls are inlined: `two(2)` is 4.
    Case {
        code: Code::TypeIndexRange,
        src: Src::Check(
            "float two(float x) { return x * 2; }
surface shader float4 shade(float4 c) {
    float y = c[two(2)];
    return c * y;
}
",
        ),
        expect: &[d(Code::TypeIndexRange, "3:17-3:23", "component index 4 is out of range for `float4`")],
    },
    // An index computed inside a function, from the call's argument.
    Case {
        code: Code::TypeIndexNotIntegral,
        src: Src::Check(
            "float pick(float4 v, float i) { return v[i / 2]; }
surface shader float4 shade(float4 c) {
    float y = pick(c, 3);
    return c * y;
}
",
        ),
        expect: &[Expect {
            notes: &["with the arguments of the call on line 3"],
            ..d(Code::TypeIndexNotIntegral, "1:42-1:47", "component index `1.5` is not a whole number")
        }],
    },
    Case {
        code: Code::TypeConstructor,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = {N, E};
    return c * k;
}
",
        ),
        expect: &[d(Code::TypeConstructor, "2:16-2:22", "constructor has 6 components; vectors have 1 to 4")],
    },
    Case {
        code: Code::TypeConstructor,
        src: Src::Text(
            "surface shader float4 shade() {
    matrix3 m = {{1, 0, 0}, {0, 1, 0}};
    return {m * N, 1};
}
",
        ),
        expect: &[d(
            Code::TypeConstructor,
            "2:17-2:39",
            "matrix constructor needs 3 rows of float3 or 4 rows of float4, found {float3, float3}",
        )],
    },
    Case {
        code: Code::TypeTexrefDimension,
        src: Src::Text(
            "surface shader float4 shade(texref t, float4 uv) {
    float4 a = texture(t, uv);
    float4 b = texture3d(t, uv);
    return a * b;
}
",
        ),
        expect: &[Expect {
            secondary: &[("2:16-2:30", "2D lookup"), ("1:36-1:37", "the texref")],
            ..d(Code::TypeTexrefDimension, "3:16-3:32", "texture used as 3D here but as 2D before")
        }],
    },
    // ---- statements ----------------------------------------------------------
    Case {
        code: Code::StmtMissingReturn,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c * 2;
}
",
        ),
        expect: &[
            d(Code::UnusedVariable, "2:12-2:13", "unused variable `k`"),
            Expect {
                secondary: &[("1:16-1:22", "declared to return `float4`")],
                ..d(Code::StmtMissingReturn, "3:1-3:2", "surface shader `shade` has no `return` statement")
            },
        ],
    },
    Case {
        code: Code::StmtUnreachable,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c * 2;
    return k;
    k = k * 2;
}
",
        ),
        expect: &[Expect {
            secondary: &[("3:5-3:14", "the function returns here")],
            ..d(Code::StmtUnreachable, "4:5-4:15", "unreachable code after `return`")
        }],
    },
    Case {
        code: Code::StmtNoEffect,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = c;
    k * 2;
    return k;
}
",
        ),
        expect: &[d(Code::StmtNoEffect, "3:5-3:11", "expression statement has no effect")],
    },
    // ---- unused ------------------------------------------------------------
    Case {
        code: Code::UnusedVariable,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float3 n = normalize(N);
    return c;
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:12-2:13", "_n")],
            ..d(Code::UnusedVariable, "2:12-2:13", "unused variable `n`")
        }],
    },
    Case {
        code: Code::UnusedParameter,
        src: Src::Text(
            "surface shader float4 shade(float4 c, float gain) {
    return c;
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:45-1:49", "_gain")],
            ..d(Code::UnusedParameter, "1:45-1:49", "unused parameter `gain`")
        }],
    },
    // ---- modifiers ---------------------------------------------------------
    Case {
        code: Code::ModifierConflict,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    vertex fragment float4 k = c * 2;
    return k;
}
",
        ),
        expect: &[Expect {
            secondary: &[("2:5-2:11", "first frequency")],
            fixes: &[("2:12-2:20", "")],
            ..d(Code::ModifierConflict, "2:12-2:20", "`fragment` contradicts the earlier `vertex`")
        }],
    },
    Case {
        code: Code::ModifierDuplicate,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    vertex vertex float4 k = c * 2;
    return k;
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:12-2:18", "")],
            ..d(Code::ModifierDuplicate, "2:12-2:18", "`vertex` is written twice")
        }],
    },
    Case {
        code: Code::ModifierPerlightContext,
        src: Src::Text(
            "light shader float4 spot(float4 color) {
    perlight float4 k = color / Sdist;
    return k;
}
",
        ),
        expect: &[Expect {
            fixes: &[("2:5-2:13", "")],
            ..d(Code::ModifierPerlightContext, "2:5-2:13", "`perlight` in a light shader")
        }],
    },
    Case {
        code: Code::ModifierPerlightContext,
        src: Src::Text(
            "surface shader float4 shade(perlight float4 c) {
    return c;
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:29-1:37", "")],
            ..d(Code::ModifierPerlightContext, "1:29-1:37", "`perlight` on a parameter of a surface shader")
        }],
    },
    Case {
        code: Code::BindSyntax,
        src: Src::Bind(LIT, &["lamp:color=[1,1,1"]),
        expect: &[d(Code::BindSyntax, "<bindings>:1:14-1:26", "unbalanced brackets")],
    },
    Case {
        code: Code::BindUnknownLight,
        src: Src::Bind(LIT, &["lmap"]),
        expect: &[Expect {
            notes: &["light shaders: lamp"],
            ..d(Code::BindUnknownLight, "<bindings>:1:9-1:13", "no light shader `lmap`; did you mean `lamp`?")
        }],
    },
    Case {
        code: Code::BindUnknownParameter,
        src: Src::Bind(LIT, &["lamp:colour=[1,1,1,1]"]),
        expect: &[Expect {
            notes: &["parameters: color"],
            ..d(Code::BindUnknownParameter, "<bindings>:1:14-1:20", "light shader `lamp` has no parameter `colour`")
        }],
    },
    Case {
        code: Code::BindValue,
        src: Src::Bind(LIT, &["lamp:position=[0,0,1],color=[1,1]"]),
        expect: &[d(Code::BindValue, "<bindings>:1:31-1:36", "parameter `color` of `lamp` takes 4 number(s), found 2")],
    },
    Case {
        code: Code::BindUnknownDeformation,
        src: Src::BindDeformation(LIT, "wobble"),
        expect: &[Expect {
            notes: &["deformation shaders: none"],
            ..d(Code::BindUnknownDeformation, "<bindings>:1:15-1:21", "no deformation shader `wobble`")
        }],
    },
    // ---- hazards (range analysis of the compiled shader) -------------------
    Case {
        code: Code::HazardDivZero,
        src: Src::Check("surface shader float4 s(texref t, float4 uv) {\n    float v = texture(t, uv)[0];\n    return {1.0 / sqrt(v), 0, 0, 1};\n}\n"),
        expect: &[Expect {
            secondary: &[],
            fixes: &[("3:19-3:26", "max(sqrt(v), 1e-6)")],
            ..d(Code::HazardDivZero, "3:13-3:26", "division by a value that may be zero")
        }],
    },
    Case {
        code: Code::HazardSqrtNegative,
        src: Src::Check("surface shader float4 s(primitive group clampf c) {\n    return {sqrt(2 * c - 1), 0, 0, 1};\n}\n"),
        expect: &[Expect {
            fixes: &[("2:18-2:27", "max(2 * c - 1, 0)")],
            ..d(Code::HazardSqrtNegative, "2:13-2:28", "square root of a value that may be negative")
        }],
    },
    Case {
        code: Code::HazardRsqrtDomain,
        src: Src::Check("surface shader float4 s(primitive group clampf c) {\n    return {rsqrt(c), 0, 0, 1};\n}\n"),
        expect: &[Expect {
            fixes: &[("2:19-2:20", "max(c, 1e-12)")],
            ..d(Code::HazardRsqrtDomain, "2:13-2:21", "`rsqrt` of a value that may be zero or negative")
        }],
    },
    Case {
        code: Code::HazardRcpZero,
        src: Src::Check("surface shader float4 s(primitive group clampf c) {\n    return {rcp(c), 0, 0, 1};\n}\n"),
        expect: &[Expect {
            fixes: &[("2:17-2:18", "max(c, 1e-6)")],
            ..d(Code::HazardRcpZero, "2:13-2:19", "`rcp` of a value that may be zero")
        }],
    },
    Case {
        code: Code::HazardLogDomain,
        src: Src::Check("surface shader float4 s(primitive group clampf c) {\n    return {log2(c), 0, 0, 1};\n}\n"),
        expect: &[Expect {
            fixes: &[("2:18-2:19", "max(c, 1e-30)")],
            ..d(Code::HazardLogDomain, "2:13-2:20", "`log2` of a value that may be zero or negative")
        }],
    },
    Case {
        code: Code::HazardPowNegative,
        src: Src::Check("surface shader float4 s(primitive group clampf c) {\n    return {pow(c - 0.5, 3), 0, 0, 1};\n}\n"),
        expect: &[Expect {
            fixes: &[("2:17-2:24", "max(c - 0.5, 0)")],
            ..d(Code::HazardPowNegative, "2:13-2:28", "`pow` with a base that may be negative")
        }],
    },
    Case {
        code: Code::HazardNormalizeZero,
        src: Src::Check("surface shader float4 s(texref t, float4 uv) {\n    float3 d = normalize(rgb(texture(t, uv)));\n    return {d, 1};\n}\n"),
        expect: &[d(Code::HazardNormalizeZero, "2:16-2:46", "`normalize` of a vector that may be zero")],
    },
    Case {
        code: Code::HazardInvertSingular,
        src: Src::Check("surface shader float4 s(float4 uv, primitive group clampf c) {\n    primitive group matrix3 m = invert({{c, 0, 0}, {0, 1, 0}, {0, 0, 1}});\n    float3 x = m * {uv[0], uv[1], 1};\n    return {x, 1};\n}\n"),
        expect: &[d(Code::HazardInvertSingular, "2:33-2:74", "`invert` of a matrix that may be singular")],
    },
    Case {
        code: Code::HazardNanOperand,
        src: Src::Check("surface shader float4 s(primitive group clampf c) {\n    return {clamp(sqrt(c - 0.5), 0, 1), 0, 0, 1};\n}\n"),
        expect: &[
            d(Code::HazardNanOperand, "2:13-2:39", "this guard may meet a NaN, and GPUs differ on what it returns"),
            Expect {
                fixes: &[("2:24-2:31", "max(c - 0.5, 0)")],
                ..d(Code::HazardSqrtNegative, "2:19-2:32", "square root of a value that may be negative")
            },
        ],
    },
    Case {
        code: Code::HazardLargeArgument,
        src: Src::Check("surface shader float4 s(primitive group clampf c) {\n    return {sin(c * 604800), 0, 0, 1};\n}\n"),
        expect: &[d(Code::HazardLargeArgument, "2:13-2:28", "the argument may be too large for f32 to keep its fraction")],
    },
    Case {
        code: Code::HazardF16Range,
        src: Src::F16("surface shader float4 s(texref t, float4 uv) {\n    fragment float v = texture(t, uv)[0] * 100000;\n    return {v, 0, 0, 1};\n}\n"),
        expect: &[d(Code::HazardF16Range, "2:24-2:50", "a value outside f16's range")],
    },
    Case {
        code: Code::LimitProfile,
        src: Src::Cost(
            "surface shader float4 busy(float4 uv) {
    fragment float x = uv[0];
    x = x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x*x;
    return {x, x, x, 1};
}
",
            "arb",
        ),
        expect: &[Expect {
            // The emitted program: 49 MULs, and 2 MOVs that pack the result
            // (`x` in `.xyz` by one, the constant `w` by the other).
            notes: &["largest contributors: line 3 (49), line 4 (2)"],
            ..d(Code::LimitProfile, "1:23-1:27", "the fragment program needs 51 ALU instructions; `arb` allows 48")
        }],
    },
    Case {
        code: Code::BudgetExceeded,
        src: Src::Budget(
            "surface shader float4 tinted(texref t, float4 uv, float4 tint) {
    return texture(t, uv) * tint + texture(t, uv * 2) * 0.5;
}
",
            "fragment.tex=1",
        ),
        expect: &[Expect {
            notes: &["largest contributors: line 2 (4)"],
            ..d(Code::BudgetExceeded, "1:23-1:29", "`tinted`: fragment tex is 2, over the budget of 1 (nv30)")
        }],
    },
    Case {
        code: Code::DeadParameter,
        src: Src::Build(
            "surface shader float4 shade(float4 uv, float4 tint) {
    float4 c = tint * 2;
    c = uv;
    return c;
}
",
        ),
        expect: &[d(Code::DeadParameter, "1:47-1:51", "parameter `tint` reaches no output")],
    },
    Case {
        code: Code::NameCallContext,
        src: Src::Text(
            "surface float3 lit(float3 n) {
    return integrate(max(dot(n, L), 0) * rgb(Cl));
}
light shader float4 lamp(float4 color) {
    return {lit(N), 1} * color;
}
",
        ),
        expect: &[d(Code::NameCallContext, "5:13-5:16", "a surface function cannot be called from a light shader")],
    },
    Case {
        code: Code::TypeMismatch,
        src: Src::Text(
            "surface shader float3 shade(float3 c) {
    return c;
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:16-1:22", "float4")],
            ..d(Code::TypeMismatch, "1:16-1:22", "a surface shader returns `float4`, not `float3`")
        }],
    },
    Case {
        code: Code::DeclMissingInitializer,
        src: Src::Text(
            "float f(float x) {
    constant float k;
    return x;
}
",
        ),
        expect: &[
            d(Code::DeclMissingInitializer, "2:20-2:21", "constant `k` has no value"),
            d(Code::UnusedVariable, "2:20-2:21", "unused variable `k`"),
        ],
    },
    Case {
        code: Code::FreqDemotion,
        src: Src::Text(
            "constant float4 q = xyz_screen();
",
        ),
        expect: &[d(Code::FreqDemotion, "1:21-1:33", "constant `q` cannot hold a fragment value")],
    },
    Case {
        code: Code::FreqDemotion,
        src: Src::Text(
            "surface shader float4 shade(texref t, float4 uv) {
    uv = texture(t, uv);
    return uv;
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:39-1:39", "fragment ")],
            ..d(Code::FreqDemotion, "2:10-2:24", "`vertex` variable `uv` cannot hold a fragment value")
        }],
    },
    Case {
        code: Code::SyntaxError,
        src: Src::Text(
            "float f(float x) {
    float return = x;
    return x;
}
",
        ),
        expect: &[
            // One report: the keyword, not also an unused variable.
            d(Code::SyntaxError, "2:11-2:17", "`return` is a keyword and cannot be used as a name"),
        ],
    },
    Case {
        code: Code::TypeOperator,
        src: Src::Text(
            "float4 f(matrix4 m, float4 v) {
    return (2 / m) * v;
}
",
        ),
        expect: &[d(Code::TypeOperator, "2:13-2:18", "cannot apply `/` to `float` and `matrix4`")],
    },
    Case {
        code: Code::ModifierFileScope,
        src: Src::Text(
            "float gain = 2;
surface shader float4 shade(float4 c) {
    return c * gain;
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:1-1:1", "constant ")],
            ..d(Code::ModifierFileScope, "1:7-1:11", "file-scope variable `gain` must be `constant`")
        }],
    },
    Case {
        code: Code::DeclMissingInitializer,
        src: Src::Text(
            "constant float gain;
surface shader float4 shade(float4 c) {
    return c * gain;
}
",
        ),
        expect: &[d(Code::DeclMissingInitializer, "1:16-1:20", "constant `gain` has no value")],
    },
    // ---- frequencies ---------------------------------------------------------
    Case {
        // The labels walk back from the operand to the texture lookup.
        code: Code::FreqDemotion,
        src: Src::Text(
            "surface shader float4 shade(texref t, float4 uv) {
    float4 surf = texture(t, uv);
    vertex float4 lit = surf * Ca;
    return lit;
}
",
        ),
        expect: &[Expect {
            secondary: &[
                ("3:5-3:11", "`lit` is declared `vertex` here"),
                ("3:25-3:29", "variable `surf` is fragment"),
                ("2:19-2:33", "`surf` is assigned a fragment value"),
            ],
            fixes: &[("3:5-3:11", "fragment")],
            ..d(Code::FreqDemotion, "3:25-3:34", "`vertex` variable `lit` cannot hold a fragment value")
        }],
    },
    Case {
        code: Code::FreqDemotion,
        src: Src::Text(
            "surface shader float4 shade(texref t, float4 uv) {
    vertex float4 c = texture(t, uv) * 0.5;
    return c;
}
",
        ),
        expect: &[Expect {
            secondary: &[
                ("2:5-2:11", "`c` is declared `vertex` here"),
                ("2:23-2:37", "`texture` lookups are always per fragment"),
            ],
            fixes: &[("2:5-2:11", "fragment")],
            ..d(Code::FreqDemotion, "2:23-2:43", "`vertex` variable `c` cannot hold a fragment value")
        }],
    },
    Case {
        code: Code::FreqParamConstraint,
        src: Src::Text(
            "float4 tint(vertex float4 c) { return c * 2; }
surface shader float4 shade(texref t, float4 uv) {
    return tint(texture(t, uv));
}
",
        ),
        expect: &[Expect {
            secondary: &[("1:13-1:19", "`c` is declared `vertex` here")],
            ..d(
                Code::FreqParamConstraint,
                "3:17-3:31",
                "parameter `c` is declared `vertex`, but this argument is fragment",
            )
        }],
    },
    Case {
        code: Code::FreqPerlightToNonperlight,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    vertex float d = max(dot(N, L), 0);
    return c * d;
}
",
        ),
        expect: &[Expect {
            secondary: &[("2:33-2:34", "`L` differs for each light")],
            fixes: &[("2:5-2:5", "perlight ")],
            ..d(
                Code::FreqPerlightToNonperlight,
                "2:22-2:39",
                "variable `d` is not `perlight` but is given a per-light value",
            )
        }],
    },
    Case {
        code: Code::FreqPerlightToNonperlight,
        src: Src::Text(
            "surface float4 lit(vertex float4 k) { return k; }
surface shader float4 shade(float4 c) {
    return c * integrate(lit(Cl));
}
",
        ),
        expect: &[Expect {
            fixes: &[("1:20-1:20", "perlight ")],
            ..d(
                Code::FreqPerlightToNonperlight,
                "3:30-3:32",
                "parameter `k` is not `perlight` but this argument is per-light",
            )
        }],
    },
    Case {
        code: Code::FreqIntegrateNotPerlight,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float4 k = integrate(c * Ca);
    return k;
}
",
        ),
        expect: &[d(Code::FreqIntegrateNotPerlight, "2:26-2:32", "`integrate` needs a per-light value")],
    },
    Case {
        code: Code::FreqIntegrateContext,
        src: Src::Text(
            "light shader float4 spot(float4 color) {
    float4 k = integrate(color);
    return k;
}
",
        ),
        expect: &[d(Code::FreqIntegrateContext, "2:16-2:25", "`integrate` in a light shader")],
    },
    Case {
        code: Code::FreqPerlightEscape,
        src: Src::Text(
            "surface shader float4 shade(float4 c) {
    float d = max(dot(N, L), 0);
    return c * d;
}
",
        ),
        expect: &[Expect {
            secondary: &[("3:16-3:17", "variable `d` is per-light"), ("2:26-2:27", "`L` differs for each light")],
            notes: &["integrate(...)"],
            ..d(Code::FreqPerlightEscape, "3:12-3:17", "a per-light value reaches the shader's result")
        }],
    },
    Case {
        code: Code::FreqIndexNotConstant,
        src: Src::Text(
            "surface shader float4 shade(float4 c, float4 uv) {
    float i = uv[0] * 3;
    float k = c[i];
    return c * k;
}
",
        ),
        expect: &[Expect {
            secondary: &[("2:15-2:24", "`i` is assigned a vertex value")],
            ..d(Code::FreqIndexNotConstant, "3:17-3:18", "component index must be a constant, but this is vertex")
        }],
    },
    Case {
        code: Code::FreqStageOutput,
        src: Src::Text(
            "deformation shader float4 ripple(texref height) {
    float4 h = texture(height, __texcoord0);
    return __position + {__normal * h[0], 0};
}
",
        ),
        expect: &[Expect {
            secondary: &[("3:37-3:38", "variable `h` is fragment")],
            ..d(
                Code::FreqStageOutput,
                "3:12-3:45",
                "a deformation shader's position must be computed per vertex, but this is fragment",
            )
        }],
    },
];

// ---- generated inputs ------------------------------------------------------

/// `main.rtsl` includes `inc1.rtsl`, which includes `inc2.rtsl`, ... 40
/// deep; the shader uses a constant from the first and from the last.
fn include_chain() -> Vec<(String, String)> {
    let mut files = vec![(
        "main.rtsl".to_string(),
        "#include \"inc1.rtsl\"\nsurface shader float4 shade(float4 c) {\n    return c * c1 * c40;\n}\n".to_string(),
    )];
    for k in 1..=40 {
        files.push((format!("inc{k}.rtsl"), format!("#include \"inc{}.rtsl\"\nconstant float c{k} = {k};\n", k + 1)));
    }
    files
}

/// A valid shader padded with a comment to one byte over 4 MiB.
fn huge_file() -> Vec<(String, String)> {
    let mut text = "surface shader float4 shade(float4 c) {\n    return c;\n}\n// ".to_string();
    let size = rtsl_compiler::syntax::MAX_FILE_SIZE + 1;
    text.push_str(&"x".repeat(size - text.len()));
    vec![("big.rtsl".to_string(), text)]
}

/// 300 nested parentheses in one initialiser.
fn deep_parens() -> Vec<(String, String)> {
    let n = 300;
    let text = format!(
        "surface shader float4 shade(float4 c) {{\n    float x = {}1{};\n    return c * x;\n}}\n",
        "(".repeat(n),
        ")".repeat(n)
    );
    vec![("deep.rtsl".to_string(), text)]
}

/// Each function calls the previous one four times: 4^10 inlined copies.
fn call_fan_out() -> Vec<(String, String)> {
    let mut text = "float f0(float x) { return x * 2; }\n".to_string();
    for k in 1..=10 {
        let j = k - 1;
        text.push_str(&format!(
            "float f{k}(float x) {{ return f{j}(x) + f{j}(x + 1) + f{j}(x + 2) + f{j}(x + 3); }}\n"
        ));
    }
    text.push_str("surface shader float4 shade(float4 c) {\n    float v = f10(c[0]);\n    return c * v;\n}\n");
    vec![("fan.rtsl".to_string(), text)]
}

// ---- running cases -----------------------------------------------------------

fn run(src: &Src) -> Analysis {
    let files: Vec<(String, String)> = match src {
        Src::Text(t) => return analyze_str(t),
        Src::Bind(t, specs) => {
            let mut a = analyze_str(t);
            let b: Vec<(String, String)> = specs.iter().map(|s| ("--light".to_string(), s.to_string())).collect();
            let _ = rtsl_compiler::binding::bind_lights(&mut a, &b);
            return a;
        }
        Src::Cost(t, prof) => {
            let mut a = analyze_str(t);
            let shader = a.select_shader(None).expect("a surface shader");
            let p = a.lower(shader, &[rtsl_compiler::lower::LightBinding::default_light()]).expect("lowers");
            let prof = rtsl_compiler::backend::cost::profile(prof).expect("profile");
            let (cost, _) = rtsl_compiler::backend::cost::measure(&p, &prof, &a.sources);
            let span = a.ast.function(shader).name.span;
            a.diagnostics.extend(rtsl_compiler::review::limits(&cost, &prof, span));
            return a;
        }
        Src::Budget(t, spec) => {
            let mut a = analyze_str(t);
            let shader = a.select_shader(None).expect("a surface shader");
            let p = a.lower(shader, &[rtsl_compiler::lower::LightBinding::default_light()]).expect("lowers");
            let prof = rtsl_compiler::backend::cost::profile("nv30").expect("profile");
            let (cost, _) = rtsl_compiler::backend::cost::measure(&p, &prof, &a.sources);
            let budget = rtsl_compiler::review::parse_budget(spec).expect("budget");
            let f = a.ast.function(shader);
            let found = rtsl_compiler::review::check_budgets(&cost, &[budget], &f.name.name, f.name.span);
            a.diagnostics.extend(found);
            return a;
        }
        Src::BindDeformation(t, name) => {
            let mut a = analyze_str(t);
            let _ = rtsl_compiler::binding::bind_deformation(&mut a, "--deformation", name);
            return a;
        }
        Src::F16(t) => {
            use rtsl_compiler::ir::range::{analyse, f16_hazards, language_input};
            let mut a = analyze_str(t);
            let shader = a.select_shader(None).expect("a surface shader");
            let p = a.lower(shader, &[rtsl_compiler::lower::LightBinding::default_light()]).expect("lowers");
            let found = f16_hazards(&p, &analyse(&p, &language_input));
            let warnings = rtsl_compiler::hazards::warnings(&a, &p, &found);
            a.diagnostics.extend(warnings);
            return a;
        }
        Src::Check(t) => {
            let config = rtsl_compiler::project::Config { profile: "nv30".into(), ..Default::default() };
            let loader = rtsl_compiler::MemoryLoader::default();
            let mut b =
                rtsl_compiler::project::analyze_bound(Path::new("input.rtsl"), t.to_string(), &loader, &config, None);
            let found = rtsl_compiler::project::review(&b, &config);
            b.analysis.diagnostics.extend(found);
            return b.analysis;
        }
        Src::Project(rel) => {
            let path = rtsl_tests::root().join(rel);
            let text = std::fs::read_to_string(&path).expect("fixture");
            let config = rtsl_compiler::project::Config::default();
            let loader = rtsl_compiler::project::loader(&path, None, &config, false);
            let mut a = analyze(&path, text, &loader, &Options::default());
            // Spans are checked against the root; paths in messages are the machine's.
            for d in &mut a.diagnostics {
                d.message = d.message.replace(&rtsl_tests::root().display().to_string(), "<root>");
            }
            return a;
        }
        Src::Target(t, target) => {
            let mut a = analyze_str(t);
            let p = a
                .lower(a.select_shader(None).unwrap(), &[rtsl_compiler::lower::LightBinding::default_light()])
                .unwrap();
            let artifact = rtsl_compiler::backend::Artifact::from_name(target).expect("a target");
            if let Err(e) = rtsl_compiler::backend::artifacts(&p, &a.sources, artifact) {
                let d = rtsl_compiler::review::target_unsupported(&a, &p, target, &e);
                a.diagnostics.push(d);
            }
            return a;
        }
        Src::Build(t) => {
            let mut a = analyze_str(t);
            let shader = a.select_shader(None).expect("a surface shader");
            let light = rtsl_compiler::lower::LightBinding::default_light();
            let p = a.lower(shader, &[light]).expect("lowers");
            let warnings = rtsl_compiler::lower::dead_parameters(&a, shader, &p);
            a.diagnostics.extend(warnings);
            return a;
        }
        Src::Files(fs) => fs.iter().map(|(p, t)| (p.to_string(), t.to_string())).collect(),
        Src::Gen(g) => g(),
    };
    let loader = files.iter().fold(MemoryLoader::default(), |l, (p, t)| l.with(p.as_str(), t.as_str()));
    let (root, text) = &files[0];
    analyze(Path::new(root), text.clone(), &loader, &Options::default())
}

/// `line:col-line:col`, 1-based, prefixed with the file when not the root.
fn at(a: &Analysis, span: Span) -> String {
    let f = a.sources.get(span.file);
    let (l1, c1) = f.line_col(span.start);
    let (l2, c2) = f.line_col(span.end);
    let file = if span.file == a.root { String::new() } else { format!("{}:", f.path.display()) };
    format!("{file}{l1}:{c1}-{l2}:{c2}")
}

fn describe(a: &Analysis, d: &Diagnostic) -> String {
    let mut s = format!("{} {} {:?} [{}]", d.code, at(a, d.primary.span), d.message, d.primary.message);
    for l in &d.secondary {
        s += &format!("\n      secondary {} {:?}", at(a, l.span), l.message);
    }
    for f in &d.fixes {
        for e in &f.edits {
            s += &format!("\n      fix {} {:?} ({})", at(a, e.span), e.replacement, f.message);
        }
    }
    for n in &d.notes {
        s += &format!("\n      note {n:?}");
    }
    s
}

fn describe_all(a: &Analysis) -> String {
    a.diagnostics.iter().map(|d| format!("    {}", describe(a, d))).collect::<Vec<_>>().join("\n")
}

fn check_case(i: usize, case: &Case) -> Result<(), String> {
    let a = run(&case.src);
    let fail =
        |why: String| Err(format!("case {i} ({}): {why}\n  actual diagnostics:\n{}", case.code, describe_all(&a)));
    let got: Vec<(Code, String, &str)> =
        a.diagnostics.iter().map(|d| (d.code, at(&a, d.primary.span), d.message.as_str())).collect();
    let want: Vec<(Code, String, &str)> = case.expect.iter().map(|e| (e.code, e.at.to_string(), e.message)).collect();
    if got != want {
        return fail(format!("expected exactly {want:#?}"));
    }
    if !case.expect.iter().any(|e| e.code == case.code) {
        return fail(format!("no `{}` among the expected diagnostics", case.code));
    }
    for (e, d) in case.expect.iter().zip(&a.diagnostics) {
        if d.severity != e.code.severity() {
            return fail(format!("`{}` has severity {:?}", d.code, d.severity));
        }
        for &(span, message) in e.secondary {
            if !d.secondary.iter().any(|l| at(&a, l.span) == span && l.message == message) {
                return fail(format!("`{}` lacks the secondary label {span} {message:?}", d.code));
            }
        }
        for &(span, replacement) in e.fixes {
            if !d.fixes.iter().flat_map(|f| &f.edits).any(|x| at(&a, x.span) == span && x.replacement == replacement) {
                return fail(format!("`{}` lacks the fix {span} {replacement:?}", d.code));
            }
        }
        for &note in e.notes {
            if !d.notes.iter().any(|n| n.contains(note)) {
                return fail(format!("`{}` lacks a note containing {note:?}", d.code));
            }
        }
    }
    Ok(())
}

#[test]
fn every_case_reports_exactly_its_diagnostics() {
    let failures: Vec<String> = CASES.iter().enumerate().filter_map(|(i, c)| check_case(i, c).err()).collect();
    assert!(failures.is_empty(), "{} of {} cases failed:\n\n{}", failures.len(), CASES.len(), failures.join("\n\n"));
}

#[test]
fn every_code_has_a_case() {
    let covered: BTreeSet<Code> = CASES.iter().map(|c| c.code).collect();
    let missing: Vec<&str> = Code::ALL.iter().filter(|c| !covered.contains(c)).map(|c| c.as_str()).collect();
    assert!(missing.is_empty(), "codes without a negative test: {missing:?}");
}

// ---- recovery ----------------------------------------------------------------

#[test]
fn a_broken_statement_does_not_hide_later_diagnostics() {
    let a = analyze_str(
        "surface shader float4 shade(texref t, float4 uv) {
    float4 k = uv % 2;
    float3 n = normalise(N);
    vertex float4 s = texture(t, uv);
    float3 m = s;
    return k * s;
}
float4 scale(float4 c) {
    return c * gain;
}
",
    );
    let got: Vec<String> = a.diagnostics.iter().map(|d| format!("{} {}", d.code, at(&a, d.primary.span))).collect();
    assert_eq!(
        got,
        [
            "syntax-error 2:19-2:22",
            "name-undefined-function 3:16-3:25",
            "freq-demotion 4:23-4:37",
            "type-mismatch 5:16-5:17",
            "name-undefined 9:16-9:20",
        ],
        "\n{}",
        describe_all(&a)
    );
}

#[test]
fn a_missing_semicolon_does_not_hide_later_diagnostics() {
    let a = analyze_str(
        "surface shader float4 shade(float4 c) {
    float4 k = c * 2
    float d = dot(N);
    return k * Ca * undefined_gain;
}
",
    );
    let got: Vec<String> = a.diagnostics.iter().map(|d| format!("{} {}", d.code, at(&a, d.primary.span))).collect();
    assert_eq!(
        got,
        ["syntax-missing 2:21-2:21", "type-arity 3:15-3:21", "name-undefined 4:21-4:35"],
        "\n{}",
        describe_all(&a)
    );
}

// ---- syntax messages -----------------------------------------------------------

/// Words that would show the parser's internals to a user: the error and
/// missing node markers, and the grammar's rule names (`binary_expression`,
/// `_expression`, `identifier`, `parameter_list_repeat1`...).
fn internal_words() -> BTreeSet<String> {
    let path = rtsl_tests::root().join("grammar/src/node-types.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("node-types.json")).expect("json");
    let mut words: BTreeSet<String> = ["ERROR", "MISSING", "identifier"].iter().map(|s| s.to_string()).collect();
    let mut stack = vec![&json];
    while let Some(v) = stack.pop() {
        match v {
            serde_json::Value::Array(xs) => stack.extend(xs),
            serde_json::Value::Object(m) => {
                if let Some(serde_json::Value::String(t)) = m.get("type") {
                    if t.contains('_') {
                        words.insert(t.clone());
                    }
                }
                stack.extend(m.values());
            }
            _ => {}
        }
    }
    assert!(words.contains("binary_expression") && words.contains("_expression"), "{words:?}");
    words
}

/// The internal words in the user-visible text of a syntax diagnostic.
fn leaks(d: &Diagnostic, internal: &BTreeSet<String>) -> Vec<String> {
    let mut texts = vec![d.message.as_str(), d.primary.message.as_str()];
    texts.extend(d.secondary.iter().map(|l| l.message.as_str()));
    texts.extend(d.notes.iter().map(String::as_str));
    texts.extend(d.fixes.iter().map(|f| f.message.as_str()));
    let mut out = Vec::new();
    for t in texts {
        for w in t.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            if internal.contains(w) || w.contains("_repeat") {
                out.push(format!("{w:?} in {t:?}"));
            }
        }
    }
    out
}

const BROKEN: &[&str] = &[
    "surface shader float4 s(float4 c) { float4 k = c +; return k; }",
    "surface shader float4 s(float4 c) { float4 k = (c * 2; return k; }",
    "surface shader float4 s(float4 c) { float4 k = {1, 1, 1, 1; return k; }",
    "surface shader float4 s(float4 c) { float4 k = max(c, 0; return k; }",
    "surface shader float4 s(float4 c) { float x = c[; return c; }",
    "surface shader float4 s(float4 c) { float x = c[0; return c; }",
    "surface shader float4 s(float4 c) { return c }",
    "surface shader float4 s(float4 c) { return c;",
    "surface shader float4 s(float4 c { return c; }",
    "surface shader float4 s(float4 c,) { return c; }",
    "surface shader float4 s(float4) { return {1, 1, 1, 1}; }",
    "surface shader float4 (float4 c) { return c; }",
    "surface shader s(float4 c) { return c; }",
    "shader float4 s(float4 c) { return c; }",
    "surface shader float4 s(primitive texref t) { return {1, 1, 1, 1}; }",
    "surface shader float4 s(float4 c) { c += 1; return c; }",
    "surface shader float4 s(float4 c) { float4 = c; return c; }",
    "surface shader float4 s(float4 c) { = c; return c; }",
    "surface shader float4 s(float4 c) { float4 k = c;; return k; }",
    "surface shader float4 s(float4 c) { float4 k = c $ 2; return k; }",
    "surface shader float4 s(float4 c) { float4 k = c ** 2; return k; }",
    "surface shader float4 s(float4 c) { float4 k = 1.2.3; return k; }",
    "surface shader float4 s(float4 c) { for (i = 0; i < 4; i = i + 1) { c = c * 2; } return c; }",
    "surface shader float4 s(float4 c) { while (true) { } return c; }",
    "surface shader float4 s(float4 c) { return c ? c : c; }",
    "surface shader float4 s(float4 c) { return c.xyz; }",
    "surface shader float4 s(float4 c) { return texture(, c); }",
    "surface shader float4 s(float4 c) { return -; }",
    "surface shader float4 s(float4 c) { return !; }",
    "surface shader float4 s(float4 c) { return c /* open",
    "surface shader float4 s(float4 c) { return c; } }",
    "surface shader float4 s(float4 c) { return c; } {",
    "#include\nsurface shader float4 s(float4 c) { return c; }",
    "#include lights.rtsl\nsurface shader float4 s(float4 c) { return c; }",
    "#include \"unterminated\nsurface shader float4 s(float4 c) { return c; }",
    "#\nsurface shader float4 s(float4 c) { return c; }",
    "constant float k = ;",
    "constant float = 2;",
    "constant k = 2;",
    "float4 f(float a, b) { return {a, a, a, 1}; }",
    "float4 f(float a float b) { return {a, b, a, 1}; }",
    "flot4 f(float a) { return {a, a, a, 1}; }",
    "surface shader flot4 s(float4 c) { return c; }",
    "surface shader float4 s(float4 c) { flot3 n; return c; }",
    "surface shader float4 s(float4 c) { vertex = c; return c; }",
    "surface shader float4 s(float4 c) { perlight; return c; }",
    "surface shader float4 s(float4 c) { primitive float4 k = c; return k; }",
    "surface shader float4 s(float4 c) { float4 k = {{1, 0}, {0, 1}; return k; }",
    "surface shader float4 s(float4 c) { return (c; }",
    "surface shader float4 s(float4 c) { return c) ; }",
    "surface shader float4 s(float4 c) { return c] ; }",
    "surface shader float4 s(float4 c) { return c @ c; }",
    "surface shader float4 s(float4 c) { return 'c'; }",
    "surface shader float4 s(float4 c) { return \"c\"; }",
    "surface shader float4 s(float4 c) { return c\u{a0}; }",
    "surface shader float4 s(float4 c) { return cé; }",
    "surface shader float4 s(float4 c) { return c; }\u{feff}",
    "surface shader",
    "surface",
    "}",
    ")",
    ";",
    "return c;",
];

#[test]
fn syntax_messages_never_show_parser_internals() {
    let internal = internal_words();
    let mut bad = Vec::new();
    for src in BROKEN {
        let a = analyze_str(src);
        let syntax: Vec<&Diagnostic> = a
            .diagnostics
            .iter()
            .filter(|d| matches!(d.code, Code::SyntaxError | Code::SyntaxMissing | Code::SyntaxUnsupportedStatement))
            .collect();
        if syntax.is_empty() {
            bad.push(format!("{src:?}: no syntax diagnostic\n{}", describe_all(&a)));
        }
        for d in syntax {
            for l in leaks(d, &internal) {
                bad.push(format!("{src:?}: {l}"));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Deletes or inserts a character at many places in the corpus shaders.
#[test]
fn syntax_messages_of_mutated_corpus_files_never_show_parser_internals() {
    let internal = internal_words();
    let mut bad = BTreeSet::new();
    for stem in rtsl_tests::CORPUS {
        let text =
            std::fs::read_to_string(rtsl_tests::root().join(format!("examples/{stem}.rtsl"))).expect("corpus file");
        // Only in code: edits inside comments change nothing.
        let mut in_code = Vec::new();
        let mut offset = 0;
        for line in text.split_inclusive('\n') {
            let code = line.split("//").next().unwrap_or("");
            in_code.extend(code.char_indices().map(|(i, _)| offset + i));
            offset += line.len();
        }
        for (k, &i) in in_code.iter().enumerate() {
            let c = text[i..].chars().next().expect("char");
            let mut variants = Vec::new();
            if !c.is_whitespace() && k % 9 == 0 {
                variants.push(format!("{}{}", &text[..i], &text[i + c.len_utf8()..]));
            }
            if k % 23 == 0 {
                let ins = [";", "(", ")", "{", "}", "=", ",", "[", "float4 ", "#", "/*"][k / 23 % 11];
                variants.push(format!("{}{ins}{}", &text[..i], &text[i..]));
            }
            for v in variants {
                let a = analyze_str(&v);
                for d in a.diagnostics.iter().filter(|d| matches!(d.code, Code::SyntaxError | Code::SyntaxMissing)) {
                    for l in leaks(d, &internal) {
                        bad.insert(l);
                    }
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.into_iter().collect::<Vec<_>>().join("\n"));
}

/// Parents of empty (MISSING) nodes are found without recursion: a
/// missing operand 50 000 parentheses deep is reported, not a stack overflow.
#[test]
fn a_missing_operand_deep_in_nested_parentheses() {
    let n = 50_000;
    let src = format!(
        "surface shader float4 s(float4 c) {{\n    float x = {}1 +{};\n    return c * x;\n}}\n",
        "(".repeat(n),
        ")".repeat(n)
    );
    let a = analyze_str(&src);
    let got: Vec<String> =
        a.diagnostics.iter().map(|d| format!("{} {} {}", d.code, at(&a, d.primary.span), d.message)).collect();
    assert_eq!(
        got,
        [
            "limit-nesting 2:272-2:273 expression nested more than 256 levels deep".to_string(),
            format!("syntax-missing 2:{c}-2:{c} expected an expression after `+`", c = 15 + n + 3),
        ]
    );
}
