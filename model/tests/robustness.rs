//! No input may panic or hang: mutations of the reference spec (seeded, deterministic) and
//! pathological inputs all give `Ok` or `Err`.

use parakin_model::{REFERENCE_SPEC, SpecError, parse};

/// splitmix64: a small seeded generator, so that every run tests the same inputs.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (n > 0).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A byte offset on a char boundary of `s`, in `0..=s.len()`.
fn boundary(rng: &mut SplitMix64, s: &str) -> usize {
    let mut i = rng.below(s.len() + 1);
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Checks that an error is well formed: diagnostics inside the source, 1-based positions.
fn check(src: &str, result: Result<parakin_model::Mechanism, SpecError>) {
    if let Err(e) = result {
        assert!(!e.diagnostics().is_empty());
        for d in e.diagnostics() {
            assert!(d.line >= 1 && d.column >= 1, "{}", d.to_line());
            assert!(d.span.start <= d.span.end && d.span.end <= src.len());
            assert!(src.is_char_boundary(d.span.start) && src.is_char_boundary(d.span.end));
            assert!(!d.message.is_empty());
        }
        assert_eq!(e.to_string().lines().count(), e.diagnostics().len());
    }
}

const SNIPPETS: &[&str] = &[
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\n",
    "0",
    "-1",
    "1e400",
    "nan",
    "inf",
    "\"x/0\"",
    "\"(((\"",
    "é",
    "#",
    "[[joint]]",
    "true",
    "\"pi\"",
    "\"\"",
    ".",
    "[[body]]\nname = \"Z\"",
];

fn mutate(rng: &mut SplitMix64, s: &str) -> String {
    if s.is_empty() {
        return SNIPPETS[rng.below(SNIPPETS.len())].to_string();
    }
    let lines: Vec<&str> = s.split_inclusive('\n').collect();
    match rng.below(6) {
        // Delete one to three lines.
        0 => {
            let at = rng.below(lines.len());
            let n = 1 + rng.below(3);
            let mut out: Vec<&str> = lines.clone();
            out.drain(at..(at + n).min(lines.len()));
            out.concat()
        }
        // Truncate.
        1 => s[..boundary(rng, s)].to_string(),
        // Duplicate a line elsewhere.
        2 => {
            let from = lines[rng.below(lines.len())];
            let mut out = lines.clone();
            out.insert(rng.below(lines.len() + 1), from);
            out.concat()
        }
        // Insert a snippet.
        3 => {
            let at = boundary(rng, s);
            format!(
                "{}{}{}",
                &s[..at],
                SNIPPETS[rng.below(SNIPPETS.len())],
                &s[at..]
            )
        }
        // Delete a few characters.
        4 => {
            let a = boundary(rng, s);
            let mut b = (a + 1 + rng.below(8)).min(s.len());
            while !s.is_char_boundary(b) {
                b += 1;
            }
            format!("{}{}", &s[..a], &s[b..])
        }
        // Swap two lines.
        _ => {
            let mut out = lines.clone();
            let (i, j) = (rng.below(lines.len()), rng.below(lines.len()));
            out.swap(i, j);
            out.concat()
        }
    }
}

#[test]
fn mutations_of_the_reference_never_panic() {
    let mut rng = SplitMix64(0x5EED_0F7A_4AC1_A500);
    let mut errors = 0;
    for round in 0..2000 {
        let mut src = REFERENCE_SPEC.to_string();
        for _ in 0..=(round % 4) {
            src = mutate(&mut rng, &src);
        }
        let result = parse(&src, "fuzz.toml");
        errors += usize::from(result.is_err());
        check(&src, result);
    }
    // Most mutations break something; the test is that none panicked.
    assert!(errors > 1000, "only {errors} of 2000 mutations failed");
}

#[test]
fn every_truncation_of_the_reference_never_panics() {
    let mut rng = SplitMix64(42);
    for _ in 0..300 {
        let at = boundary(&mut rng, REFERENCE_SPEC);
        let src = &REFERENCE_SPEC[..at];
        check(src, parse(src, "cut.toml"));
    }
}

#[test]
fn every_single_line_deletion_is_handled() {
    let lines: Vec<&str> = REFERENCE_SPEC.split_inclusive('\n').collect();
    for i in 0..lines.len() {
        let mut kept = lines.clone();
        kept.remove(i);
        let src = kept.concat();
        check(&src, parse(&src, "cut.toml"));
    }
}

#[test]
fn pathological_inputs() {
    let deep_array = format!("x = {}{}", "[".repeat(100_000), "]".repeat(100_000));
    let deep_table = format!("x = {}1{}", "{ a = ".repeat(100_000), " }".repeat(100_000));
    let deep_expr = REFERENCE_SPEC.replacen(
        "g = 9.81",
        &format!("g = \"{}9.81{}\"", "(".repeat(100_000), ")".repeat(100_000)),
        1,
    );
    let long_expr = REFERENCE_SPEC.replacen(
        "g = 9.81",
        // 50 000 terms: 600 kB, within `MAX_SPEC_BYTES`.
        &format!("g = \"{}\"", vec!["0.0001962"; 50_000].join(" + ")),
        1,
    );
    let chain: String = (0..20_000)
        .map(|i| format!("p{i} = \"p{} + 1\"\n", i + 1))
        .collect::<String>()
        + "p20000 = 0\n";
    let long_chain =
        REFERENCE_SPEC.replacen("[parameters]\n", &format!("[parameters]\n{chain}"), 1);
    let long_cycle = REFERENCE_SPEC.replacen(
        "[parameters]\n",
        &format!(
            "[parameters]\n{}p20000 = \"p0\"\n",
            &chain[..chain.len() - "p20000 = 0\n".len()]
        ),
        1,
    );
    let many_bodies: String = REFERENCE_SPEC.to_string()
        + &(0..5_000)
            .map(|i| {
                format!(
                    "[[body]]\nname = \"x{i}\"\nmass = 1\ncom = [0, 0, 0]\ninertia = [1, 1, 1]\n"
                )
            })
            .collect::<String>();
    let inputs: Vec<(&str, String)> = vec![
        ("empty", String::new()),
        ("nul", "\0".to_string()),
        ("garbage", "\u{feff}ÿ\u{1F600}[[[".to_string()),
        ("deep array", deep_array),
        ("deep table", deep_table),
        ("deep expression", deep_expr),
        ("long expression", long_expr.clone()),
        ("long parameter chain", long_chain.clone()),
        ("long parameter cycle", long_cycle.clone()),
        ("many unreached bodies", many_bodies.clone()),
    ];
    for (what, src) in &inputs {
        let result = parse(src, "big.toml");
        match (&result, *what) {
            (Ok(_), "long expression" | "long parameter chain") => {}
            (Err(e), "long expression" | "long parameter chain") => panic!("{what}: {e}"),
            (Ok(_), _) => panic!("{what} parsed"),
            (Err(_), _) => {}
        }
        check(src, result);
    }
    let e = parse(&long_cycle, "big.toml").expect_err("cycle");
    assert_eq!(e.diagnostics().len(), 1);
    assert!(
        e.diagnostics()[0]
            .message
            .starts_with("parameters form a cycle: `p0` -> `p1` -> ")
    );
    let e = parse(&many_bodies, "big.toml").expect_err("unreached");
    assert_eq!(e.diagnostics().len(), 5_000);
}
