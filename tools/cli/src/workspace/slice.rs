//! Which slices a run maps, and their grids: two coordinates over their ranges, the
//! others at home.

/// Up to this many coordinates every pair is a slice; above it, only the pairs of
/// neighbouring coordinates (q1, q2), (q2, q3), … (see [`default_pairs`]).
pub const ALL_PAIRS_UP_TO: usize = 6;

/// The two coordinates of a slice, indices into q, `first < second`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pair {
    /// The coordinate along the x axis of the map.
    pub first: usize,
    /// The coordinate along the y axis.
    pub second: usize,
}

impl Pair {
    /// The two coordinates' names out of `names` (in the order of q); an error naming the
    /// pair where `names` is too short for it.
    pub fn names<'a>(&self, names: &'a [String]) -> Result<(&'a str, &'a str), String> {
        match (names.get(self.first), names.get(self.second)) {
            (Some(a), Some(b)) => Ok((a, b)),
            _ => Err(format!(
                "slice q{} × q{}: the mechanism has {} coordinates",
                self.first + 1,
                self.second + 1,
                names.len()
            )),
        }
    }
}

/// The slices of a run without `--pair`: every pair (i, j), i < j, for at most
/// [`ALL_PAIRS_UP_TO`] coordinates (15 slices for 6), else the dof − 1 pairs of neighbours
/// (i, i + 1), so that the count grows linearly; none for a single coordinate.
pub fn default_pairs(dof: usize) -> Vec<Pair> {
    if dof <= ALL_PAIRS_UP_TO {
        (0..dof)
            .flat_map(|first| (first + 1..dof).map(move |second| Pair { first, second }))
            .collect()
    } else {
        (0..dof - 1)
            .map(|first| Pair {
                first,
                second: first + 1,
            })
            .collect()
    }
}

/// `--pair a,b`: two different coordinates by name or by 1-based number, put in q's order.
pub fn parse_pair(text: &str, names: &[String]) -> Result<Pair, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [a, b] = parts.as_slice() else {
        return Err(format!(
            "--pair needs two coordinates separated by a comma, got `{text}`"
        ));
    };
    let index = |part: &str| -> Result<usize, String> {
        if let Some(i) = names.iter().position(|n| n == part) {
            return Ok(i);
        }
        match part.parse::<usize>() {
            Ok(k) if (1..=names.len()).contains(&k) => Ok(k - 1),
            _ => Err(format!(
                "--pair: no coordinate `{part}`; the coordinates are {} (or 1 to {})",
                names.join(", "),
                names.len()
            )),
        }
    };
    let (i, j) = (index(a)?, index(b)?);
    if i == j {
        return Err(format!(
            "--pair needs two different coordinates, got `{}` twice",
            names.get(i).map_or(*a, String::as_str)
        ));
    }
    Ok(Pair {
        first: i.min(j),
        second: i.max(j),
    })
}

/// `n` ≥ 2 equally spaced values over `[lo, hi]`, both ends included exactly (`hi` alone
/// for n = 1, none for n = 0).
pub fn grid([lo, hi]: [f64; 2], n: usize) -> Vec<f64> {
    let last = n.saturating_sub(1) as f64;
    (0..n)
        .map(|k| {
            if k + 1 == n {
                hi
            } else {
                lo + (hi - lo) * (k as f64 / last)
            }
        })
        .collect()
}

/// A grid point's configuration: home with the pair's coordinates set; `None` where the
/// pair is not two coordinates of `home`.
pub fn configuration(home: &[f64], pair: Pair, first: f64, second: f64) -> Option<Vec<f64>> {
    let mut q = home.to_vec();
    *q.get_mut(pair.first)? = first;
    *q.get_mut(pair.second)? = second;
    Some(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_all_pairs_for_few_coordinates_and_neighbours_for_many() {
        assert_eq!(default_pairs(5).len(), 10);
        assert_eq!(default_pairs(6).len(), 15);
        assert_eq!(
            default_pairs(3),
            vec![
                Pair {
                    first: 0,
                    second: 1
                },
                Pair {
                    first: 0,
                    second: 2
                },
                Pair {
                    first: 1,
                    second: 2
                },
            ]
        );
        let many = default_pairs(9);
        assert_eq!(many.len(), 8);
        assert!(many.iter().all(|p| p.second == p.first + 1));
        assert!(default_pairs(1).is_empty());
    }

    #[test]
    fn pairs_parse_by_name_or_number() {
        let names: Vec<String> = ["beta", "phi", "s"].map(String::from).to_vec();
        let p = |first, second| Pair { first, second };
        assert_eq!(parse_pair("beta,s", &names), Ok(p(0, 2)));
        assert_eq!(parse_pair("s, beta", &names), Ok(p(0, 2)));
        assert_eq!(parse_pair("2,3", &names), Ok(p(1, 2)));
        for bad in ["beta", "beta,beta", "beta,x", "0,1", "1,4", "a,b,c", ""] {
            assert!(parse_pair(bad, &names).is_err(), "{bad}");
        }
    }

    #[test]
    fn grids_include_both_ends() {
        assert_eq!(grid([-0.2, 0.2], 2), vec![-0.2, 0.2]);
        let g = grid([0.26, 0.34], 5);
        assert_eq!((g[0], g[4]), (0.26, 0.34));
        assert!((g[2] - 0.30).abs() < 1e-15);
        assert!(g.windows(2).all(|w| w[0] < w[1]));
    }
}
