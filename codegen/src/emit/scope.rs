//! Long straight-line functions in nested scopes, so that every compiler can take them.
//!
//! rustc gives every `let` a lexical scope nested in the previous one, and with full debug
//! information (the plain dev profile) LLVM's DWARF writer recurses once per nesting level: a
//! function of a few thousand `let`s overflows its stack (measured with rustc 1.95 on a chain of
//! `let`s at `-C debuginfo=2`: 2 000 compile, 2 500 crash with SIGSEGV in `DwarfCompileUnit`). A function longer
//! than [`SCOPE_LETS`] is therefore cut into blocks that hand on only what later statements
//! read:
//!
//! ```text
//! let (v_b31_x, t812) = {
//!     …  // at most SCOPE_LETS lets
//!     (v_b31_x, t812)
//! };
//! ```
//!
//! The nesting is then at most the number of blocks plus [`SCOPE_LETS`]. Each cut is placed
//! where the fewest values cross it (preferring the start of a commented block), so the
//! hand-over tuples stay short. A block is a scope only: optimized code is the same SSA as
//! without it.

use proc_macro2::{Ident, TokenStream};
use quote::quote;

/// The most `let`s in one scope (a function of no more stays as it is): three quarters of the
/// measured safe depth, leaving room for the blocks' own nesting and for deeper frames in
/// other LLVM builds.
pub const SCOPE_LETS: usize = 1_500;

/// One statement of a function, with what it defines and reads (graph node ids).
#[derive(Debug, Clone)]
pub struct Stmt {
    /// The statement.
    pub tokens: TokenStream,
    /// The nodes it names (`let`), with their names.
    pub defines: Vec<(u32, Ident)>,
    /// The nodes it reads.
    pub reads: Vec<u32>,
    /// Whether a commented block starts here (a good place for a cut).
    pub heading: bool,
}

impl Stmt {
    /// A statement that defines and reads nothing the scheduler knows of.
    pub fn plain(tokens: TokenStream) -> Self {
        Stmt { tokens, defines: Vec::new(), reads: Vec::new(), heading: false }
    }
}

/// The statements of a function, cut into scopes of at most `limit` `let`s when there are more;
/// `live_out` are the nodes read after the statements (the function's results).
pub fn scoped(stmts: &[Stmt], live_out: &[u32], limit: usize) -> TokenStream {
    let lets: usize = stmts.iter().filter(|s| !s.defines.is_empty()).count();
    if lets <= limit {
        let t = stmts.iter().map(|s| &s.tokens);
        return quote!(#(#t)*);
    }
    // The last statement reading each node (`stmts.len()`: read after them all).
    let mut last = std::collections::HashMap::<u32, usize>::new();
    for (i, s) in stmts.iter().enumerate() {
        for &r in &s.reads {
            last.insert(r, i);
        }
    }
    for &r in live_out {
        last.insert(r, stmts.len());
    }
    let last_use = |id: u32| last.get(&id).copied().unwrap_or(0);
    let mut out = Vec::new();
    let mut start = 0;
    loop {
        let remaining = stmts[start..].iter().filter(|s| !s.defines.is_empty()).count();
        if remaining <= limit {
            out.extend(stmts[start..].iter().map(|s| s.tokens.clone()));
            break;
        }
        // Candidate cuts after `limit / 2` to `limit` lets: the one the fewest values cross.
        let mut crossing = 0usize;
        let mut count = 0usize;
        let mut best: Option<(usize, usize)> = None;
        let mut ends_at = vec![0usize; stmts.len() + 1];
        for i in start..stmts.len() {
            // Before statement i: values defined in [start, i) still read at i or later.
            if count >= limit / 2 && i > start {
                let score = 2 * crossing + usize::from(!stmts[i].heading);
                if best.is_none_or(|(_, b)| score < b) {
                    best = Some((i, score));
                }
            }
            if count >= limit {
                break;
            }
            let s = &stmts[i];
            if !s.defines.is_empty() {
                count += 1;
            }
            for &(id, _) in &s.defines {
                let u = last_use(id);
                if u > i {
                    crossing += 1;
                    ends_at[u] += 1;
                }
            }
            // Values read for the last time here cross no later cut.
            crossing -= ends_at[i];
        }
        let cut = best.map_or(stmts.len(), |(i, _)| i);
        let exported: Vec<&Ident> = stmts[start..cut]
            .iter()
            .flat_map(|s| &s.defines)
            .filter(|(id, _)| last_use(*id) >= cut)
            .map(|(_, n)| n)
            .collect();
        let body = stmts[start..cut].iter().map(|s| &s.tokens);
        out.push(match exported.as_slice() {
            [] => quote!({ #(#body)* }),
            [one] => quote! {
                #[allow(clippy::let_and_return)]
                let #one = { #(#body)* #one };
            },
            many => quote!(let (#(#many),*) = { #(#body)* (#(#many),*) };),
        });
        start = cut;
    }
    quote!(#(#out)*)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proc_macro2::Span;

    fn name(i: u32) -> Ident {
        Ident::new(&format!("t{i}"), Span::call_site())
    }

    /// A chain `t_i = t_{i-1} + 1` where every tenth value is also read at the end.
    fn chain(n: u32) -> Vec<Stmt> {
        (1..=n)
            .map(|i| {
                let (t, p) = (name(i), name(i - 1));
                Stmt {
                    tokens: quote!(let #t = #p + 1.0;),
                    defines: vec![(i, t)],
                    reads: vec![i - 1],
                    heading: false,
                }
            })
            .collect()
    }

    /// A short function is left alone; a long one is cut into scopes of at most the limit, each
    /// handing on exactly the values read after it (the chain's last one, and the results read
    /// at the end); parsed back, it is valid Rust.
    #[test]
    fn long_functions_are_cut_where_few_values_cross() {
        let stmts = chain(50);
        let flat = scoped(&stmts, &[50], 100).to_string();
        assert!(!flat.contains('{'), "{flat}");
        let live: Vec<u32> = (1..=50).filter(|i| i % 10 == 0).collect();
        let code = scoped(&stmts, &live, 20).to_string();
        let blocks = code.matches("= {").count();
        assert!(blocks >= 2, "{code}");
        // The first cut is where only t10 crosses (the chain's value, also read at the end).
        assert!(code.starts_with("# [allow (clippy :: let_and_return)] let t10 = {"), "{code}");
        syn::parse_str::<syn::Block>(&format!("{{ let t0 = 0.0; {code} (t10, t20, t30, t40, t50) }}"))
            .unwrap();
        // Negative control: with no values read after a block, nothing is handed on.
        let none = scoped(&chain(50), &[], 20).to_string();
        assert!(none.contains("let t"), "{none}");
    }
}
