//! The structural check of generated code: `syn` parses it, every literal is finite, the API
//! items are there, no `let` binding is shadowed.

use super::*;

/// Generated Rust checked with `syn`: it parses as a file; every float literal is finite and no
/// raw identifier or raw string is emitted; outside string literals, no comment marker of the
/// emitter is left and no block comment opens (comments are not tokens, so these two look at
/// the text); the API items are there with their signatures, the model's counts and its
/// fingerprint; `mod frame` and `mod cylinder` define each constant once; and no `let` rebinds
/// a function's parameter or a name bound before it in the same or an enclosing block (a
/// shadowed value is read from the wrong binding). Returns a description of the first problem.
pub(super) fn check_code(code: &str, model: &Model) -> Result<(), String> {
    let file = syn::parse_file(code).map_err(|e| format!("does not parse as Rust: {e}"))?;
    let mut lits = Literals::default();
    lits.visit_file(&file);
    if let Some(problem) = lits.problem {
        return Err(problem);
    }
    let outside = outside_literals(code, &lits.strings);
    if outside.contains("__vdcgen_comment") {
        return Err("a comment marker of the emitter is left".into());
    }
    if outside.contains("/*") {
        return Err("a block comment in generated code".into());
    }

    let sig = |text: String| syn::parse_str::<syn::Signature>(&text).map(|s| s.to_token_stream().to_string());
    let (nc, nd) = (model.cylinders.len(), model.drives.len());
    for expected in [
        format!("fn cylinder_forces(state: &State) -> Result<[f64; {nc}], DomainError>"),
        format!("fn drive_torques(state: &State) -> Result<[f64; {nd}], DomainError>"),
        "fn evaluate(state: &State) -> Result<Solution, DomainError>".to_string(),
        "fn evaluate_into(state: &State, out: &mut Solution) -> Result<(), DomainError>".to_string(),
    ] {
        let want = sig(expected.clone()).map_err(|e| format!("bad expectation {expected}: {e}"))?;
        let found = file.items.iter().any(|item| {
            matches!(item, syn::Item::Fn(f) if matches!(f.vis, syn::Visibility::Public(_))
                && f.sig.to_token_stream().to_string() == want)
        });
        if !found {
            return Err(format!("missing `pub {expected}`"));
        }
    }
    let public = |vis: &syn::Visibility| matches!(vis, syn::Visibility::Public(_));
    for name in ["State", "Solution"] {
        if !file.items.iter().any(|i| matches!(i, syn::Item::Struct(s) if public(&s.vis) && s.ident == name))
        {
            return Err(format!("missing `pub struct {name}`"));
        }
    }
    let consts = |items: &[syn::Item]| -> Vec<(String, String)> {
        items
            .iter()
            .filter_map(|i| match i {
                syn::Item::Const(c) => Some((c.ident.to_string(), c.expr.to_token_stream().to_string())),
                _ => None,
            })
            .collect()
    };
    let top = consts(&file.items);
    let value = |name: &str| top.iter().find(|(n, _)| n == name).map(|(_, v)| v.replace('_', ""));
    let counts = [
        ("COORDINATES", model.coordinates.len().to_string()),
        ("CYLINDERS", nc.to_string()),
        ("FRAMES", model.frames.len().to_string()),
        ("MODEL_FINGERPRINT", format!("{:#018x}", model.fingerprint)),
    ];
    for (name, n) in counts {
        let got = value(name);
        if got.as_deref().map(|v| v.trim_end_matches("usize").trim_end_matches("u64")) != Some(n.as_str()) {
            return Err(format!("`{name}` is {got:?}, not {n}"));
        }
    }
    for m in ["frame", "cylinder"] {
        let items = file.items.iter().find_map(|i| match i {
            syn::Item::Mod(md) if public(&md.vis) && md.ident == m => md.content.as_ref().map(|c| &c.1),
            _ => None,
        });
        let items = items.ok_or(format!("missing `pub mod {m}`"))?;
        let mut names: Vec<String> = consts(items).into_iter().map(|c| c.0).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("`mod {m}` defines `{}` twice", w[0]));
        }
    }
    let mut bindings = Bindings::default();
    bindings.visit_file(&file);
    bindings.problem.map_or(Ok(()), Err)
}

/// `code` with every occurrence of the literal texts `literals` replaced by `""`, longest first
/// where several start at one place, in one pass from the left (every literal text starts with
/// a quote, so only the quotes are candidates).
fn outside_literals(code: &str, literals: &[String]) -> String {
    let mut seen = HashSet::new();
    let mut texts: Vec<&str> = literals.iter().map(String::as_str).filter(|s| seen.insert(*s)).collect();
    texts.sort_by_key(|s| std::cmp::Reverse(s.len()));
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(at) = rest.find(['"', '\'']) {
        out.push_str(&rest[..at]);
        let tail = &rest[at..];
        match texts.iter().find(|t| tail.starts_with(**t)) {
            Some(t) => {
                out.push_str("\"\"");
                rest = &tail[t.len()..];
            }
            None => {
                out.push_str(&tail[..1]);
                rest = &tail[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// Every string literal's source text (for the text-level checks), and the first float literal
/// that is not finite, raw identifier or raw string.
#[derive(Default)]
pub(super) struct Literals {
    strings: Vec<String>,
    problem: Option<String>,
}

impl Literals {
    fn literal(&mut self, text: String) {
        if text.starts_with('r') || text.starts_with("br") {
            self.problem.get_or_insert(format!("raw string {text}"));
        }
        if text.starts_with('"') || text.starts_with('\'') {
            self.strings.push(text);
        }
    }

    /// Macro arguments are tokens, not syntax: their literals are looked at one by one.
    fn tokens(&mut self, tokens: proc_macro2::TokenStream) {
        for t in tokens {
            match t {
                proc_macro2::TokenTree::Literal(l) => self.literal(l.to_string()),
                proc_macro2::TokenTree::Group(g) => self.tokens(g.stream()),
                proc_macro2::TokenTree::Ident(i) => self.visit_ident(&i),
                proc_macro2::TokenTree::Punct(_) => {}
            }
        }
    }
}

impl<'ast> Visit<'ast> for Literals {
    fn visit_lit_str(&mut self, l: &'ast syn::LitStr) {
        self.literal(l.token().to_string());
    }

    fn visit_lit_char(&mut self, l: &'ast syn::LitChar) {
        self.literal(l.token().to_string());
    }

    fn visit_lit_float(&mut self, l: &'ast syn::LitFloat) {
        if !l.base10_parse::<f64>().is_ok_and(f64::is_finite) {
            self.problem.get_or_insert(format!("float literal `{l}` is not finite"));
        }
    }

    fn visit_ident(&mut self, i: &'ast proc_macro2::Ident) {
        if i.to_string().starts_with("r#") {
            self.problem.get_or_insert(format!("raw identifier `{i}`"));
        }
    }

    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        syn::visit::visit_macro(self, m);
        self.tokens(m.tokens.clone());
    }
}

/// Per function, the names bound so far in each enclosing block (the outermost: parameters).
#[derive(Default)]
pub(super) struct Bindings {
    function: String,
    scopes: Vec<HashSet<String>>,
    problem: Option<String>,
}

impl Bindings {
    fn function(&mut self, sig: &syn::Signature, block: &syn::Block) {
        self.function = sig.ident.to_string();
        let mut params = PatNames::default();
        for arg in &sig.inputs {
            if let syn::FnArg::Typed(t) = arg {
                params.visit_pat(&t.pat);
            }
        }
        self.scopes = vec![params.0.into_iter().collect()];
        self.visit_block(block);
        self.scopes.clear();
    }
}

impl<'ast> Visit<'ast> for Bindings {
    fn visit_item_fn(&mut self, f: &'ast syn::ItemFn) {
        self.function(&f.sig, &f.block);
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        self.function(&f.sig, &f.block);
    }

    fn visit_block(&mut self, b: &'ast syn::Block) {
        self.scopes.push(HashSet::new());
        syn::visit::visit_block(self, b);
        self.scopes.pop();
    }

    fn visit_local(&mut self, l: &'ast syn::Local) {
        // The initializer is evaluated before the pattern binds.
        if let Some(init) = &l.init {
            self.visit_local_init(init);
        }
        let mut names = PatNames::default();
        names.visit_pat(&l.pat);
        for name in names.0 {
            if self.scopes.iter().any(|s| s.contains(&name)) {
                let what =
                    if self.scopes[0].contains(&name) { "rebinds its parameter" } else { "binds again" };
                self.problem.get_or_insert(format!(
                    "`fn {}` {what} `{name}` (a shadowed value is read from the wrong binding)",
                    self.function
                ));
            }
            if let Some(s) = self.scopes.last_mut() {
                s.insert(name);
            }
        }
    }
}

/// The names a pattern binds.
#[derive(Default)]
pub(super) struct PatNames(Vec<String>);

impl<'ast> Visit<'ast> for PatNames {
    fn visit_pat_ident(&mut self, p: &'ast syn::PatIdent) {
        self.0.push(p.ident.to_string());
        syn::visit::visit_pat_ident(self, p);
    }
}

/// The code check rejects what it is meant to reject.
#[test]
fn code_check_catches_broken_code() {
    let spec = seeded_model(11, 0.0);
    let model = Model::from_str_named(&spec.yaml, "random.yaml").expect("a valid random model");
    let code = Config::new().generate(&model).expect("generate").code;
    check_code(&code, &model).expect("the real code passes");
    // Comment openers inside string literals are text, not comments.
    let names = code.replacen("pub const MODEL_NAME: &str = \"", "pub const MODEL_NAME: &str = \"/* // ", 1);
    check_code(&names, &model).expect("comment openers inside a string literal pass");
    let at = code.find("pub fn evaluate_into").expect("evaluate_into");
    let body = at + code[at..].find("let ").expect("a let");
    let name_end = body + 4 + code[body + 4..].find(' ').expect("a name");
    let first_let = code[body..name_end].to_string();
    let after = body + code[body..].find(";\n").expect("the first let ends") + 2;
    let broken = [
        ("a brace removed", code.replacen('}', "", 1)),
        ("a bracket added", code.replacen('[', "[[", 1)),
        ("a comment marker left", code.replacen("// ", "// __vdcgen_comment!(\"x\"); ", 1)),
        ("an open string", code.replacen("\"", "", 1)),
        ("a non-finite literal", code.replacen(" 0.0", " 1e999", 1)),
        ("a stray character", code.replacen(';', ";\u{20ac}", 1)),
        ("a shadowed binding", format!("{}{first_let} = 0.0; {}", &code[..body], &code[body..])),
        ("a rebound parameter", format!("{}let state = 0.0; {}", &code[..body], &code[body..])),
        ("a missing item", code.replace("pub fn cylinder_forces", "pub fn forces")),
        ("a block comment", code.replacen(";\n", "; /* x */\n", 1)),
        ("a raw identifier", format!("{}let r#type = 0.0; {}", &code[..body], &code[body..])),
        ("a wrong count", code.replace("pub const FRAMES: usize = ", "pub const FRAMES: usize = 1 + ")),
        (
            "a shadowing in a nested block",
            format!("{}{{ {first_let} = 0.0; }} {}", &code[..after], &code[after..]),
        ),
    ];
    for (what, text) in broken {
        assert!(check_code(&text, &model).is_err(), "the check misses {what}");
    }
}
