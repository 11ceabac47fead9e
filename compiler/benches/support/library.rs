//! The generated library the front-end benches check.

/// A shader library of about `lines` lines: plain and surface functions,
/// each calling earlier ones, and surface shaders that use them.
pub fn library(lines: usize) -> String {
    let mut s = String::new();
    let mut i = 0;
    while s.lines().count() < lines {
        // Call chains four deep, as in a real library of helpers.
        let prev = if i % 4 == 0 { "x".to_string() } else { format!("f{}(x * 0.5, t)", i - 1) };
        s.push_str(&format!(
            "// helper {i}\nfloat3 f{i}(float3 x, texref t) {{\n    float3 a = x * {i}.0 + {{1, 2, 3}};\n    float b = dot(a, x);\n    float4 c = texture(t, {{a[0], a[1], 0, 1}});\n    float3 d = normalize(a) * clamp(b, 0, 1);\n    float3 e = select(b > 0.5, d, rgb(c));\n    return e + {prev};\n}}\n"
        ));
        if i % 5 == 4 {
            s.push_str(&format!(
                "surface shader float4 s{i}(texref tex, float4 uv) {{\n    float3 n = N;\n    n = normalize(n);\n    perlight float d = max(dot(n, L), 0);\n    float3 c = f{i}(rgb(uv), tex);\n    return {{c * integrate(d * rgb(Cl)), 1}};\n}}\n"
            ));
        }
        i += 1;
    }
    s
}
