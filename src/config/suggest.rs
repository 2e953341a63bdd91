//! "Did you mean" suggestions for misspelt option keys and keywords, by edit distance.

/// The candidate closest to `word`, if it is close enough to be a likely
/// misspelling: at most one edit per three characters (at least one, and fewer
/// than the word's length), counting
/// a swap of two neighbours as one edit and ignoring case; failing that, the
/// only candidate that `word` (3+ characters) is a prefix of (`gamma` →
/// `gamma_correction`). Ties go to the earlier candidate.
pub fn did_you_mean<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let word_lower = word.to_lowercase();
    let limit = (word.chars().count() / 3).max(1);
    let mut best: Option<(usize, &'a str)> = None;
    for &candidate in candidates {
        if candidate.is_empty() {
            continue;
        }
        let d = edit_distance(&word_lower, &candidate.to_lowercase());
        // d < length: replacing every character ("w" → "x") is no misspelling.
        if d <= limit && d < word_lower.chars().count() && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, candidate));
        }
    }
    if let Some((_, candidate)) = best {
        return Some(candidate);
    }
    if word_lower.chars().count() >= 3 {
        let mut prefixed = candidates
            .iter()
            .filter(|c| c.to_lowercase().starts_with(&word_lower));
        if let (Some(&only), None) = (prefixed.next(), prefixed.next()) {
            return Some(only);
        }
    }
    None
}

/// Optimal-string-alignment distance: insertions, deletions, substitutions
/// and transpositions of adjacent characters each cost 1.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // d[i][j] = distance between a[..i] and b[..j], stored row by row.
    let width = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * width];
    for (i, row) in d.chunks_mut(width).enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[..width].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * width + j] + 1) // delete a[i-1]
                .min(d[i * width + j - 1] + 1) // insert b[j-1]
                .min(d[(i - 1) * width + j - 1] + cost); // substitute
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * width + j - 2] + 1); // swap neighbours
            }
            d[i * width + j] = v;
        }
    }
    d[a.len() * width + b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("azimut", "azimuth"), 1);
        assert_eq!(edit_distance("smaples", "samples"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("abc", ""), 3);
    }

    #[test]
    fn suggestions() {
        let keys = [
            "azimuth",
            "elevation",
            "gamma_correction",
            "point_size",
            "point_neighbors",
            "fov",
        ];
        assert_eq!(did_you_mean("azimut", &keys), Some("azimuth"));
        assert_eq!(did_you_mean("Elevaiton", &keys), Some("elevation"));
        assert_eq!(did_you_mean("gamma", &keys), Some("gamma_correction"));
        assert_eq!(did_you_mean("fo", &keys), Some("fov"));
        assert_eq!(did_you_mean("point", &keys), None, "ambiguous prefix");
        assert_eq!(did_you_mean("banana", &keys), None);
        assert_eq!(did_you_mean("w", &["x", "y", "z"]), None);
    }
}
