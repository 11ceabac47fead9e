//! "Did you mean" ranking: an edit distance in which look-alike characters
//! (1/l/I, 0/O, 5/S) cost half an edit, then a preference for candidates
//! whose type fits the use.

/// Cost of substituting `a` by `b`, in half-edits.
fn subst_cost(a: char, b: char) -> usize {
    if a == b {
        return 0;
    }
    const LOOKALIKE: &[&[char]] = &[&['1', 'l', 'I', 'i'], &['0', 'O', 'o'], &['5', 'S', 's'], &['2', 'Z', 'z']];
    if a.eq_ignore_ascii_case(&b) || LOOKALIKE.iter().any(|g| g.contains(&a) && g.contains(&b)) {
        1
    } else {
        2
    }
}

/// Optimal-string-alignment distance in half-edits.
pub fn distance(a: &str, b: &str) -> usize {
    distance_within(a, b, usize::MAX).unwrap_or(usize::MAX)
}

/// [`distance`] when it is at most `limit`, else `None` (found early: once
/// a whole row exceeds the limit, so does the end). Names of suggestion
/// size are compared on the stack (this runs for every candidate).
fn distance_within(a: &str, b: &str, limit: usize) -> Option<usize> {
    const N: usize = 80;
    let (n, m) = (a.chars().count(), b.chars().count());
    if n >= N || m >= N {
        let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
        return osa(&a, &b, limit, &mut vec![0; 3 * (m + 1)]);
    }
    let (mut ac, mut bc) = (['\0'; N], ['\0'; N]);
    a.chars().zip(ac.iter_mut()).for_each(|(c, slot)| *slot = c);
    b.chars().zip(bc.iter_mut()).for_each(|(c, slot)| *slot = c);
    osa(&ac[..n], &bc[..m], limit, &mut [0; 3 * N])
}

/// The table three rows at a time in `rows` (row `i` at `(i % 3) * (m + 1)`).
fn osa(a: &[char], b: &[char], limit: usize, rows: &mut [usize]) -> Option<usize> {
    let w = b.len() + 1;
    let at = |i: usize, j: usize| (i % 3) * w + j;
    for (j, cell) in rows[..w].iter_mut().enumerate() {
        *cell = 2 * j;
    }
    for i in 1..=a.len() {
        rows[at(i, 0)] = 2 * i;
        let mut best = 2 * i;
        for j in 1..w {
            let mut v = (rows[at(i - 1, j)] + 2)
                .min(rows[at(i, j - 1)] + 2)
                .min(rows[at(i - 1, j - 1)] + subst_cost(a[i - 1], b[j - 1]));
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(rows[at(i - 2, j - 2)] + 2);
            }
            rows[at(i, j)] = v;
            best = best.min(v);
        }
        if best > limit {
            return None;
        }
    }
    let d = rows[at(a.len(), b.len())];
    (d <= limit).then_some(d)
}

/// A candidate name and whether its type (and perlight-ness) fits the use.
pub struct Candidate<'a> {
    pub name: &'a str,
    pub fits: bool,
}

/// At most the first 24 characters of `text`, for quoting input in a
/// message (a megabyte literal is quoted as its start and `…`).
pub fn excerpt(text: &str) -> String {
    match text.char_indices().nth(24) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_string(),
    }
}

/// Names longer than this (in characters) get no suggestions.
pub const MAX_SUGGEST_LEN: usize = 64;

/// The largest distance (in half-edits) a suggestion for a name of `len`
/// characters may have. One-letter names are all one edit apart: only case
/// and look-alikes.
fn limit(len: usize) -> usize {
    if len <= 1 {
        1
    } else {
        2 * (len / 3).clamp(1, 3)
    }
}

/// The lengths (in characters) a suggestion for `wanted` can have: each
/// character of difference is a whole edit. Callers skip other names before
/// collecting candidates.
pub fn length_window(wanted: &str) -> std::ops::RangeInclusive<usize> {
    let len = wanted.chars().count();
    let d = limit(len) / 2;
    len.saturating_sub(d)..=len + d
}

/// The best suggestions, best first (at most three).
pub fn rank<'a>(wanted: &str, candidates: impl IntoIterator<Item = Candidate<'a>>) -> Vec<&'a str> {
    let len = wanted.chars().count();
    // The distance takes time and memory in the product of the lengths.
    if len > MAX_SUGGEST_LEN {
        return Vec::new();
    }
    let limit = limit(len);
    let mut scored: Vec<(usize, bool, &str)> = candidates
        .into_iter()
        .filter(|c| c.name != wanted)
        // Each character of length difference is a whole edit (2).
        .filter(|c| 2 * c.name.chars().take(len + limit + 1).count().abs_diff(len) <= limit)
        .filter_map(|c| Some((distance_within(wanted, c.name, limit)?, !c.fits, c.name)))
        .collect();
    scored.sort();
    scored.dedup_by(|a, b| a.2 == b.2);
    scored.into_iter().take(3).map(|(_, _, n)| n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookalikes_rank_first() {
        assert!(distance("C1", "Cl") < distance("C1", "Ca"));
        let got = rank("C1", [Candidate { name: "Ca", fits: true }, Candidate { name: "Cl", fits: true }]);
        assert_eq!(got, vec!["Cl", "Ca"]);
    }

    #[test]
    fn deletion_is_one_edit() {
        assert_eq!(distance("ledgedensity", "edgedensity"), 2);
        assert_eq!(
            rank(
                "ledgedensity",
                [Candidate { name: "edgedensity", fits: true }, Candidate { name: "indensity", fits: true }]
            ),
            vec!["edgedensity"]
        );
    }

    #[test]
    fn the_bounded_distance_is_the_full_tables() {
        // The whole table, as the definition reads.
        fn full(a: &str, b: &str) -> usize {
            let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
            let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
            for i in 0..=a.len() {
                for j in 0..=b.len() {
                    d[i][j] = if i == 0 || j == 0 {
                        2 * (i + j)
                    } else {
                        let mut v = (d[i - 1][j] + 2)
                            .min(d[i][j - 1] + 2)
                            .min(d[i - 1][j - 1] + subst_cost(a[i - 1], b[j - 1]));
                        if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                            v = v.min(d[i - 2][j - 2] + 2);
                        }
                        v
                    };
                }
            }
            d[a.len()][b.len()]
        }
        let names = [
            "",
            "a",
            "ab",
            "ba",
            "Cl",
            "C1",
            "noise3D",
            "nosie3d",
            "texture",
            "edgedensity",
            "ledgedensity",
            "xyz_screen",
            "xzy_scren",
            "ö𝔵",
        ];
        for a in names {
            for b in names {
                let d = full(a, b);
                assert_eq!(distance(a, b), d, "{a} {b}");
                for limit in 0..8 {
                    assert_eq!(distance_within(a, b, limit), (d <= limit).then_some(d), "{a} {b} within {limit}");
                }
            }
        }
        // Past the stack buffers.
        let (long, longer) = ("ab".repeat(45), format!("{}ba", "ab".repeat(44)));
        assert_eq!(distance(&long, &longer), full(&long, &longer));
        assert_eq!(distance(&long, "ab"), full(&long, "ab"));
    }

    #[test]
    fn type_fit_breaks_ties() {
        let got = rank("xa", [Candidate { name: "xb", fits: false }, Candidate { name: "xc", fits: true }]);
        assert_eq!(got, vec!["xc", "xb"]);
    }

    #[test]
    fn far_names_are_not_suggested() {
        assert!(rank("foo", [Candidate { name: "texture", fits: true }]).is_empty());
    }
}
