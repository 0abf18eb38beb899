//! "Did you mean …?": the known names offered for an unknown one, and the likely typo.

use super::show::shown;

/// The closest of `known` to `name` (ignoring case), when it is close enough to be a typo: at
/// most a third of its length in edits (insertions, deletions, substitutions, adjacent
/// transpositions), and not `name` itself. Public for the other readers of names (the motion
/// CSV's columns), so that every "did you mean" follows one rule.
pub fn suggest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    // Optimal string alignment over chars, case folded: "lfit" is one edit from "lift".
    let distance = |a: &str, b: &str| strsim::osa_distance(&a.to_lowercase(), &b.to_lowercase());
    let limit = (name.chars().count() / 3).max(1);
    known
        .iter()
        .map(|k| (distance(name, k), *k))
        .filter(|&(d, k)| d <= limit && k != name)
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

/// "one of: a, b, c (did you mean `b`?)" for an unknown name.
pub(super) fn one_of(name: &str, known: &[&str]) -> String {
    const SHOWN: usize = 20;
    let mut list: Vec<String> = known.iter().take(SHOWN).map(|k| format!("`{}`", shown(k))).collect();
    if known.len() > SHOWN {
        list.push(format!("… ({} in all)", known.len()));
    }
    let mut s =
        if known.is_empty() { "none is declared".to_string() } else { format!("one of {}", list.join(", ")) };
    if let Some(k) = suggest(name, known) {
        s.push_str(&format!(" (did you mean `{}`?)", shown(k)));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_the_closest_name_within_a_third_of_its_length() {
        let known = ["lift", "tilt", "extension"];
        assert_eq!(suggest("lfit", &known), Some("lift"), "a transposition is one edit");
        assert_eq!(suggest("LIFT", &known), Some("lift"), "case is ignored");
        assert_eq!(suggest("extnsoin", &known), Some("extension"));
        assert_eq!(suggest("lift", &known), None, "the name itself is no suggestion");
        assert_eq!(suggest("slew", &known), None);
        assert_eq!(suggest("", &known), None);
    }

    #[test]
    fn one_of_lists_the_known_names_and_the_likely_one() {
        assert_eq!(one_of("lfit", &["lift", "tilt"]), "one of `lift`, `tilt` (did you mean `lift`?)");
        assert_eq!(one_of("x\ny", &["a\tb"]), "one of `a\\tb`");
        assert_eq!(one_of("x", &[]), "none is declared");
        let many: Vec<String> = (0..21).map(|i| format!("n{i}")).collect();
        let many: Vec<&str> = many.iter().map(String::as_str).collect();
        let text = one_of("zz", &many);
        assert!(text.starts_with("one of `n0`, `n1`, "), "{text}");
        assert!(text.ends_with(", `n19`, … (21 in all)"), "{text}");
    }
}
