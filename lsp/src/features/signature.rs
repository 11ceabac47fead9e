//! Signature help: the overloads of the call the cursor is in, with the
//! argument under the cursor. Found on the text, not the tree, so that it
//! works in a call still being typed (a syntax error).

use lsp_types::{ParameterInformation, ParameterLabel, SignatureHelp, SignatureInformation};

use super::Ctx;

/// How far back to look for the call's opening parenthesis.
const SCAN: usize = 4096;

/// The called name and the index of the argument at `offset`.
fn call_at(text: &str, offset: usize) -> Option<(&str, u32)> {
    let bytes = text.as_bytes();
    let lo = offset.saturating_sub(SCAN);
    let (mut depth, mut commas) = (0i32, 0u32);
    let mut i = offset.min(bytes.len());
    while i > lo {
        i -= 1;
        match bytes[i] {
            b')' | b'}' | b']' => depth += 1,
            b'(' | b'{' | b'[' if depth > 0 => depth -= 1,
            b'(' => {
                let end = text[..i].trim_end().len();
                let start = text[..end]
                    .char_indices()
                    .rev()
                    .find(|&(_, c)| !(c.is_ascii_alphanumeric() || c == '_'))
                    .map_or(0, |(p, c)| p + c.len_utf8());
                let name = &text[start..end];
                return (!name.is_empty()).then_some((name, commas));
            }
            b'{' | b'[' | b';' => return None,
            b',' if depth == 0 => commas += 1,
            _ => {}
        }
    }
    None
}

/// `(float3, float3) -> float` as a signature label with parameter ranges.
fn signature(name: &str, params: &[String], ret: &str, doc: Option<&str>) -> SignatureInformation {
    let mut label = format!("{name}(");
    let mut parameters = Vec::new();
    for (i, p) in params.iter().enumerate() {
        if i > 0 {
            label.push_str(", ");
        }
        let start = label.encode_utf16().count() as u32;
        label.push_str(p);
        parameters.push(ParameterInformation {
            label: ParameterLabel::LabelOffsets([start, label.encode_utf16().count() as u32]),
            documentation: None,
        });
    }
    label.push_str(&format!(") -> {ret}"));
    SignatureInformation {
        label,
        documentation: doc.map(|d| lsp_types::Documentation::String(d.to_string())),
        parameters: Some(parameters),
        active_parameter: None,
    }
}

pub fn signature_help(cx: &Ctx, offset: usize) -> Option<SignatureHelp> {
    let text = &cx.a.sources.get(cx.a.root).text;
    let (name, arg) = call_at(text, offset)?;
    let mut sigs = Vec::new();
    if let Some(b) = rtsl_compiler::ir::builtin::BUILTINS.iter().find(|b| b.name == name) {
        for s in b.sigs {
            let (params, ret) = s.split_once(" -> ").unwrap_or((s, "?"));
            let params = params.trim_start_matches('(').trim_end_matches(')');
            let list: Vec<String> = params.split(", ").filter(|p| !p.is_empty()).map(str::to_string).collect();
            sigs.push(signature(name, &list, ret, Some(b.doc)));
        }
    }
    for f in cx.a.ast.functions.iter().filter(|f| f.name.name == name && !f.kind.is_shader()) {
        let params: Vec<String> =
            f.params.iter().map(|p| format!("{} {}", p.ty.map_or("?", |t| t.name()), p.name.name)).collect();
        sigs.push(signature(name, &params, f.ret.map_or("?", |t| t.name()), None));
    }
    if sigs.is_empty() {
        return None;
    }
    // The first overload with enough parameters is the active one.
    let active = sigs.iter().position(|s| s.parameters.as_ref().is_some_and(|p| p.len() as u32 > arg)).unwrap_or(0);
    Some(SignatureHelp { signatures: sigs, active_signature: Some(active as u32), active_parameter: Some(arg) })
}

#[cfg(test)]
mod tests {
    use super::call_at;

    #[test]
    fn finds_the_call_and_argument_under_the_cursor() {
        let t = "x = mix(a, f(b, c), ";
        assert_eq!(call_at(t, t.len()), Some(("mix", 2)));
        assert_eq!(call_at(t, 15), Some(("f", 1)));
        assert_eq!(call_at(t, 14), Some(("f", 0)));
        assert_eq!(call_at("x = {1, 2", 9), None);
        assert_eq!(call_at("(a, b", 5), None);
        assert_eq!(call_at("é(", 3), None, "not a name");
    }
}
