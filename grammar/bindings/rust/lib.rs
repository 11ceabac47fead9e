//! tree-sitter grammar for RTSL, the Stanford Real-Time Shading Language.
//!
//! ```
//! let mut parser = tree_sitter::Parser::new();
//! parser.set_language(&tree_sitter_rtsl::LANGUAGE.into()).unwrap();
//! let tree = parser.parse("float f(float x) { return x; }", None).unwrap();
//! assert!(!tree.root_node().has_error());
//! ```

use tree_sitter_language::LanguageFn;

extern "C" {
    fn tree_sitter_rtsl() -> *const ();
}

/// The tree-sitter [`LanguageFn`] for this grammar.
pub const LANGUAGE: LanguageFn = unsafe { LanguageFn::from_raw(tree_sitter_rtsl) };

/// The content of the [`node-types.json`] file for this grammar.
pub const NODE_TYPES: &str = include_str!("../../src/node-types.json");

/// Syntax highlighting query (frequency modifiers have their own capture).
pub const HIGHLIGHTS_QUERY: &str = include_str!("../../queries/highlights.scm");
/// Scopes, definitions and references.
pub const LOCALS_QUERY: &str = include_str!("../../queries/locals.scm");
/// Foldable ranges.
pub const FOLDS_QUERY: &str = include_str!("../../queries/folds.scm");
/// Indentation.
pub const INDENTS_QUERY: &str = include_str!("../../queries/indents.scm");

#[cfg(test)]
mod tests {
    use tree_sitter::{Parser, Query};

    fn language() -> tree_sitter::Language {
        super::LANGUAGE.into()
    }

    #[test]
    fn loads_grammar() {
        let mut parser = Parser::new();
        parser.set_language(&language()).expect("grammar ABI matches the runtime");
    }

    #[test]
    fn queries_compile() {
        for (name, q) in [
            ("highlights", super::HIGHLIGHTS_QUERY),
            ("locals", super::LOCALS_QUERY),
            ("folds", super::FOLDS_QUERY),
            ("indents", super::INDENTS_QUERY),
        ] {
            if let Err(e) = Query::new(&language(), q) {
                panic!("{name}.scm does not compile: {e}");
            }
        }
    }

    #[test]
    fn corpus_examples_parse_without_errors() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
        let mut parser = Parser::new();
        parser.set_language(&language()).unwrap();
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "rtsl") {
                let text = std::fs::read_to_string(&path).unwrap();
                let tree = parser.parse(&text, None).unwrap();
                assert!(!tree.root_node().has_error(), "{}: {}", path.display(), tree.root_node().to_sexp());
                n += 1;
            }
        }
        assert!(n >= 5, "expected the five corpus shaders, found {n}");
    }
}
