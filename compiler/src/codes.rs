//! Stable diagnostic codes, grouped by phase. Each entry's text is what
//! `rtsl check --explain CODE` prints; keep it the user documentation.

use crate::diagnostic::Severity;

macro_rules! codes {
    ($( $variant:ident = $name:literal, $sev:ident, $summary:literal, $doc:literal; )*) => {
        /// A stable, kebab-case diagnostic code.
        #[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Code { $($variant),* }

        impl Code {
            /// Every code, in documentation order.
            pub const ALL: &'static [Code] = &[$(Code::$variant),*];
            pub fn as_str(self) -> &'static str {
                match self { $(Code::$variant => $name),* }
            }
            pub fn severity(self) -> Severity {
                match self { $(Code::$variant => Severity::$sev),* }
            }
            /// One line, used as the SARIF rule description.
            pub fn summary(self) -> &'static str {
                match self { $(Code::$variant => $summary),* }
            }
            /// The long explanation, with an example.
            pub fn doc(self) -> &'static str {
                match self { $(Code::$variant => $doc),* }
            }
            pub fn from_name(name: &str) -> Option<Code> {
                Code::ALL.iter().copied().find(|c| c.as_str() == name)
            }
        }
    };
}

codes! {
    SyntaxError = "syntax-error", Error, "The text does not parse here.",
"The parser met a token it cannot use at this point. The message names the
unexpected text and, where it can, what was expected instead. The rest of the
file is still parsed and checked.

    float x = 1 +;      // unexpected `;`, expected an expression";
    SyntaxMissing = "syntax-missing", Error, "A required token or part is missing.",
"A token the grammar requires is absent, most often the `;` that ends a
statement or a closing bracket. The parser inserts it and goes on.

    float x = 1         // expected `;` after declaration";
    SyntaxUnsupportedDirective = "syntax-unsupported-directive", Error, "A preprocessor directive other than #include.",
"Only `#include \"file.rtsl\"` is supported. Other directives (`#define`,
`#ifdef`, `#pragma`, ...) are reported once each and ignored; the rest of the
file is still checked.";

    SyntaxUnsupportedStatement = "syntax-unsupported-statement", Error, "An `if`, `while` or `for` statement.",
"RTSL programs are straight-line code: the hardware it targets runs every
instruction for every vertex and fragment. An `if`, `while` or `for`
statement is parsed whole, reported once and skipped, and the statements
after it are checked as usual. Choose between values with
`select(condition, a, b)` (both are evaluated); unroll a loop by hand.";
    IncludeNotFound = "include-not-found", Error, "An #include names a file that cannot be read.",
"The path is resolved relative to the including file, then in each include
directory (`-I DIR`), in order. Until it is found, undefined names are not
reported: the missing file may declare them.";
    IncludeOutsideProject = "include-outside-project", Error, "An include that resolves outside the project.",
"`rtsl check`, `build` and `cost` read included files only inside the
project: the directory of the nearest `rtsl.toml` (else of the checked
file), and the `-I` / `include` directories. A path elsewhere (`/etc/passwd`,
`../../secrets`) is not read, so a shader cannot make a CI log quote another
file; device and `/proc` files are never read. `--allow-include-anywhere`
lifts the project bound for a trusted shader.";
    IncludeCycle = "include-cycle", Error, "Files include each other in a cycle.",
"Includes are include-once, so a cycle does not loop, but it is almost
always a mistake: a file that includes itself, or `a.rtsl` including
`b.rtsl` including `a.rtsl`. The note gives the chain.";

    LimitFileSize = "limit-file-size", Error, "A file is larger than the compiler accepts.",
"Files over 4 MiB are not parsed. Shader sources of that size are generated
data; split them or load the data as a texture.";
    LimitNesting = "limit-nesting", Error, "Expressions are nested too deeply.",
"Expressions nested more than 256 levels deep (parentheses, calls, operators)
are not analysed; the outer expression is treated as erroneous.";
    LimitIncludeDepth = "limit-include-depth", Error, "Includes are nested too deeply.",
"An include chain more than 32 files deep is cut off at that depth.";
    LimitInlineSize = "limit-inline-size", Error, "Inlining the shader's calls would produce too much code.",
"Functions are inlined at each call, so the analysed program can be far larger
than the source. Analysis stops, reporting this once, when (a) the inlined
program passes 200 000 expression nodes (a function calling another four times,
eight levels deep, is 65 536 copies), (b) calls and expressions nest more than
512 levels (a call counts 4), or (c) frequency inference needs more passes than
its budget (long chains of assignments that feed earlier variables). No further
frequency errors are reported after it.";

    LimitProfile = "limit-profile", Error, "A stage needs more than the hardware profile allows.",
"The cost of one stage (instructions, ALU or texture instructions,
temporaries, interpolants, textures; counted on the emitted program where
the profile has a back end) is over the limit of the chosen profile
(`--profile nv30|arb|modern`; the limits and the specifications they come
from are in `compiler/backend/profiles/`). The note lists the source lines that
contribute most. Move work to a lower frequency, or use a larger profile.";
    TargetUnsupported = "target-unsupported", Error, "The chosen assembly target cannot express the shader.",
"The ARB and NV30 profiles have no instruction for some operations in some
stages (`sin` in an ARB vertex program, derivatives, matrices computed in a
GPU stage), and fixed register files. `rtsl build --target arb|nv30` then
writes nothing and exits 1, naming the profile, the stage and the
expression. Compute the value at another frequency (a matrix per primitive
group, on the host), or build for WGSL or GLSL.";
    BudgetExceeded = "budget-exceeded", Error, "A shader is over a cost budget set for the library.",
"Budgets (`rtsl check --budget fragment.instructions=120`, or a `[budget]`
table in `rtsl.toml`) cap a stage's counters on the chosen profile, so a CI
lint of a shader library catches a shader that grew too expensive. The note
lists the source lines that contribute most.";
    HazardDivZero = "hazard-div-zero", Warning, "A division by a value that may be zero.",
"Range analysis (over the compiled program, from the ranges the language
gives its inputs: texture results and `clampf` values in [0, 1], unit
vectors, constants) finds that the divisor can be 0, so the quotient can be
infinite or NaN. The label gives the divisor's range. Keep it away from
zero when it cannot be negative:

    float x = 1.0 / sqrt(v);                // v = texture(...)[0] can be 0
    float x = 1.0 / max(sqrt(v), 1e-6);     // the fix offered

Operands the analysis knows nothing of (positions, matrix products) are not
reported: a hazard needs a bound that holds the bad value.";
    HazardSqrtNegative = "hazard-sqrt-negative", Warning, "The square root of a value that may be negative.",
"The argument's range reaches below 0, where `sqrt` is NaN. Clamp it:
`sqrt(max(x, 0))`, or take `abs` where the sign is noise.

    sqrt(2 * c - 1)        // c a clampf: the argument is in [-1, 1]";
    HazardRsqrtDomain = "hazard-rsqrt-domain", Warning, "`rsqrt` of a value that may be zero or negative.",
"`rsqrt(x)` is infinite at 0 and NaN below. Keep the argument positive:
`rsqrt(max(x, 1e-12))`.";
    HazardRcpZero = "hazard-rcp-zero", Warning, "`rcp` of a value that may be zero.",
"`rcp(x)` is infinite at 0. Keep the argument away from zero:
`rcp(max(x, 1e-6))` for a value that cannot be negative.";
    HazardLogDomain = "hazard-log-domain", Warning, "`log2` of a value that may be zero or negative.",
"`log2(0)` is minus infinity and `log2` of a negative value NaN. Keep the
argument positive: `log2(max(x, 1e-30))`.";
    HazardPowNegative = "hazard-pow-negative", Warning, "`pow` with a base that may be negative.",
"GPUs compute `pow(b, e)` as `exp2(e * log2(b))`, which is NaN for a negative
`b` whatever `e` is (even 2). Clamp the base, `pow(max(b, 0), e)`, or
multiply out small whole powers.

    pow(dot(N, H), 20)     // dot(N, H) is in [-1, 1]";
    HazardNormalizeZero = "hazard-normalize-zero", Warning, "`normalize` of a vector that may be the zero vector.",
"The vector's length range holds 0, and a zero vector normalizes to NaN on
most GPUs (the reference keeps the zero vector).
Choose a fallback for the degenerate case, for example
`select(length(v) > 1e-6, normalize(v), {0, 0, 1})`, or add a small offset
where the direction does not matter there. The vectors of the lighting
context (`N`, `E`, `L`, `H`) are the language's and never reported;
their degenerate configurations are in the hard-case suite.";
    HazardInvertSingular = "hazard-invert-singular", Warning, "`invert` of a matrix that may be singular.",
"The determinant's range holds 0, where the inverse does not exist (every
entry NaN). Invert matrices whose rows cannot become dependent, or build
the inverse from the transform's parts.";
    HazardNanOperand = "hazard-nan-operand", Warning, "`min`, `max` or `clamp` of a value that may be NaN.",
"An operand may be NaN because of a hazard reported upstream, and what
`min`, `max` and `clamp` return for NaN differs between GPUs (IEEE `minNum`
returns the other operand; some hardware returns NaN, some the first
operand). The clamp does not guard the value: fix the hazard that makes the
NaN.";
    HazardLargeArgument = "hazard-large-argument", Warning, "`sin`, `cos`, `floor` or `frac` of a value that may be very large.",
"The argument may reach 8192 (2^13) or more, where f32 keeps fewer than 10
bits of its fraction: a clock that runs for hours makes `frac(time)`
jerky and `sin(time)` stepped. Wrap the value on the host (`time` modulo the
animation's period) or at a lower frequency. Reported where the range is
known, such as a scene's time.";
    HazardF16Range = "hazard-f16-range", Warning, "A value outside the range f16 holds, where f16 is asked for.",
"With half precision requested (`rtsl tune`'s f16 variants), a fragment
value may exceed 65504 in magnitude (it becomes infinite) or have all its
non-zero values under 2^-14 (flushed or subnormal). Keep the value in
f32, or rescale it.";
    NameUndefined = "name-undefined", Error, "A name that is not declared.",
"No local, parameter, file-scope constant or predefined variable of this name
is visible here. Look-alike names are suggested first (`C1` for `Cl`), then
names one or two edits away whose type fits.";
    NameUndefinedFunction = "name-undefined-function", Error, "A call to a function that does not exist.",
"Neither a user function nor a built-in has this name. Close names are
suggested.";
    NameUsedBeforeDeclaration = "name-used-before-declaration", Error, "A local is used before the statement that declares it.",
"Bodies are straight-line code, and a local exists from its declaration on.

    float y = x * 2;    // `x` is declared on the next line
    float x = 1;";
    NameNotInContext = "name-not-in-context", Error, "A predefined variable used where it does not exist.",
"Predefined variables depend on the context: `P`, `N`, `L`, `Cl`... exist in
surface shaders and `surface` functions (and, except `Cl` and `Ca`, in light
shaders and `light` functions); plain functions see none of them. Make the
function a `surface` function, or pass the value as a parameter.";
    NameCallContext = "name-call-context", Error, "A surface or light function called from another context.",
"A `surface` function sees the surface context (`N`, `L`, `Cl`, `integrate`) and
can only be called from surface shaders and surface functions; a `light`
function likewise only from light shaders and light functions. Plain
functions can be called from anywhere.";
    NameRedefined = "name-redefined", Error, "A name declared twice in one scope.",
"A local may not repeat a parameter or an earlier local of the same function,
and file-scope constants and shader names must be unique. Shadowing a
predefined variable or a built-in function is allowed.";
    NameDuplicateFunction = "name-duplicate-function", Error, "Two functions with the same name and parameter types.",
"Overloads must differ in their parameter types. (A user function may share
a built-in's signature: it then replaces the built-in.)";
    NameRecursion = "name-recursion", Error, "A function calls itself, directly or through others.",
"Functions are inlined, so recursion cannot be compiled. The note gives the
cycle.";
    NameUninitialized = "name-uninitialized", Error, "A local is read before any value is assigned to it.",
"A declaration without an initialiser leaves the variable undefined until
its first assignment.";
    NameAssignReadonly = "name-assign-readonly", Error, "An assignment to a predefined variable or a file-scope constant.",
"Predefined variables (`N`, `__position`, ...) and file-scope constants are
read-only. Declare a local copy: `fragment float3 n = N; n = normalize(n);`.";

    TypeMismatch = "type-mismatch", Error, "A value of the wrong type.",
"Initialisers, assignments and return values must have exactly the declared
type (a shader returns `float4`) (`clampf` types convert to and from the
`float` type of the same size). There is no implicit scalar-to-vector
conversion in declarations: write `{x, x, x}`.";
    TypeOperator = "type-operator", Error, "An operator applied to types it does not accept.",
"`+ - * /` work component-wise on floats of equal size, with a scalar
broadcast to any size; `matrix * vector` and `matrix * matrix` need matching
sizes; comparisons take scalars and give `bool`; `&& || !` take `bool`.";
    TypeArity = "type-arity", Error, "A call with the wrong number of arguments.",
"No function or built-in of this name takes this many arguments. The
candidates are listed.";
    TypeNoOverload = "type-no-overload", Error, "No overload accepts these argument types.",
"The argument types do not match any signature of the function. Component-
wise built-ins accept a scalar in place of any vector argument.";
    TypeIndexBase = "type-index-base", Error, "Indexing a value that has no components.",
"`v[i]` works on `float2`...`float4` (giving a `float`) and on matrices
(giving a row).";
    TypeIndexRange = "type-index-range", Error, "A component index out of range.",
"Components count from 0: a `float4` has components 0 to 3.";
    TypeIndexNotIntegral = "type-index-not-integral", Error, "A component index that is not a whole number.",
"All literals are floats, so `v[1]` is fine but `v[1.5]` is not.";
    TypeIndexUnknown = "type-index-unknown", Error, "A component index whose value the compiler cannot know.",
"A component index selects a register component, so the compiler must know
it: it must fold to a number once calls are inlined, from literals,
`constant` variables, file-scope constants and built-ins or functions called
on them (`uv[floor(K)]`, `uv[two(1)]`). A `constant` shader parameter is set
per draw by the application, so it cannot be an index.";
    LiteralOverflow = "literal-overflow", Warning, "A number beyond the range of a 32-bit float.",
"GPUs compute in 32-bit floats, whose largest value is about 3.4e38. A
literal beyond it (`1e39`) is compiled as the largest float of its sign, on
every target and in the reference interpreter, rather than as infinity,
which no target can write as a literal.";
    TypeConstructor = "type-constructor", Error, "A brace constructor with unusable elements.",
"`{...}` concatenates float scalars and vectors into a float of at most 4
components (`{v3, 1}` is a `float4`); a list of 3 `{float3}` or 4 `{float4}`
lists is a matrix, row by row.";
    TypeTexrefDimension = "type-texref-dimension", Error, "One texture used with lookups of two dimensions.",
"A `texref` takes its dimension from the lookups that use it: `texture`
(2D), `texture3d` (3D) or `texturecube` (cube). Using one texref with two
kinds of lookup is an error.";

    StmtMissingReturn = "stmt-missing-return", Error, "A function or shader without a return statement.",
"Every function and shader returns a value: its body must contain a `return`
statement (statements after it are reported as unreachable).";
    StmtUnreachable = "stmt-unreachable", Warning, "Code after a return statement.",
"Statements after `return` are never executed.";
    StmtNoEffect = "stmt-no-effect", Warning, "An expression statement that computes a value and drops it.",
"RTSL has no side effects, so an expression statement does nothing. Did you
mean to assign it?";

    UnusedVariable = "unused-variable", Warning, "A local whose value is never read.",
"The variable is declared (and maybe assigned) but never used. Start its name
with `_` to silence this.";
    DeadParameter = "dead-parameter", Warning, "A shader parameter whose value reaches no output.",
"The parameter is read, but only by computations whose results are never
used: the compiled program has no input for it. Reported by `rtsl build`.";
    UnusedParameter = "unused-parameter", Warning, "A parameter that is never read.",
"Start its name with `_` to silence this.";

    ModifierConflict = "modifier-conflict", Error, "Two different frequencies on one declaration.",
"A declaration has at most one of `constant`, `primitive group`, `vertex`,
`fragment` (plus, optionally, `perlight`).";
    ModifierDuplicate = "modifier-duplicate", Warning, "The same modifier written twice.",
"Remove the repeated modifier.";
    ModifierPerlightContext = "modifier-perlight-context", Error, "`perlight` outside surface context.",
"Only surface shaders and `surface` functions are instanced per light.";
    ModifierFileScope = "modifier-file-scope", Error, "A file-scope declaration that is not `constant`.",
"Variables at file scope must be `constant` (and initialised): there is no
other storage outside shaders and functions.";
    DeclMissingInitializer = "decl-missing-initializer", Error, "A constant without an initialiser.",
"A `constant` declaration must give its value.";

    BindSyntax = "bind-syntax", Error, "A light binding that does not parse.",
"`--light NAME[:key=value,...]`: values are numbers or bracketed vectors
(`lightcolor=[1,1,1,1]`), and `position=[x,y,z]` or `[x,y,z,w]` is the
light's eye-space position.";
    BindUnknownLight = "bind-unknown-light", Error, "A binding names a light shader that does not exist.",
"Light shaders come from the file, its includes, `--light-file` and the
`light_files` of `rtsl.toml`. `default_light` is the built-in headlight.";
    BindUnknownParameter = "bind-unknown-parameter", Error, "A binding sets a parameter the light shader does not have.",
"The note lists the light shader's parameters.";
    BindValue = "bind-value", Error, "A bound value of the wrong size or type.",
"A `float` parameter takes one number, a `float3` three; only float
parameters can be bound from the command line.";
    BindUnknownDeformation = "bind-unknown-deformation", Error, "A binding names a deformation shader that does not exist.",
"`--deformation NAME` (or `deformation` in `rtsl.toml`) must name a
deformation shader of the file or its includes.";
    FreqDemotion = "freq-demotion", Error, "A value flows to a lower computation frequency.",
"Frequencies order `constant < primitive group < vertex < fragment`. A value
computed at one frequency can be promoted to a higher one (a vertex value is
interpolated per fragment) but never demoted: a fragment value cannot feed a
vertex variable. The labels show which operand made the value too high and
where that came from. Raise the variable's frequency, or compute the operand
earlier.";
    FreqParamConstraint = "freq-param-constraint", Error, "An argument computed at a higher frequency than its parameter allows.",
"A parameter declared with a frequency is a constraint: the argument is
promoted to it, and may not be higher.";
    FreqPerlightToNonperlight = "freq-perlight-to-nonperlight", Error, "A per-light value stored in a variable declared without `perlight`.",
"A perlight value has one instance per bound light. Add `perlight` to the
declaration, or sum the lights with `integrate(...)`.";
    FreqIntegrateNotPerlight = "freq-integrate-not-perlight", Error, "`integrate` applied to a value that does not vary per light.",
"`integrate(e)` sums `e` over the bound lights, so `e` must be perlight (use
`L`, `H`, `Sdist`, `Cl` or a perlight variable).";
    FreqIntegrateContext = "freq-integrate-context", Error, "`integrate` outside surface context.",
"Only surface shaders and `surface` functions see the lights.";
    FreqPerlightEscape = "freq-perlight-escape", Error, "A per-light value reaches the shader's result.",
"The result of a surface shader is one colour; a perlight value must be
summed with `integrate(...)` first.";
    FreqIndexNotConstant = "freq-index-not-constant", Error, "A component index that is not a constant.",
"`v[i]` selects a register component at compile time: `i` must have
constant frequency.";
    FreqStageOutput = "freq-stage-output", Error, "A deformation shader's position computed per fragment.",
"A deformation shader returns the vertex position, so its result must be at
most `vertex` frequency (no texture lookups, no `xyz_screen`).";
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
