use super::*;
use crate::sim::encounter::Builtin;

/// A small valid model: a root `L` (2 bins) and a changing `\dot h` (3 bins, parent `L`).
const SMALL: &str = r#"# labels_initial
"L", "\dot h"
# G_initial
0 1
0 0
# r_initial
2 3
# N_initial
3 1 1 2 0 5 1 1
# labels_transition
"L", "\dot h(t)", "\dot h(t+1)"
# G_transition
0 0 1
0 0 1
0 0 0
# r_transition
2 3 3
# N_transition
9 1 0 1 9 1 0 1 9 9 1 0 1 9 1 0 1 9
# boundaries
500 1200 3000
-2000 -250 250 2000
# resample_rates
0 0.25
"#;

fn parse_str(text: &str) -> Result<Model> {
    parse(text, Path::new("model.txt"))
}

/// The error message of `text`, which must fail at `line`.
fn fails_at(text: &str, line: usize) -> String {
    match parse_str(text) {
        Err(Error::Parse { line: l, msg, .. }) => {
            assert_eq!(l, line, "{msg}");
            msg
        }
        other => panic!("expected a parse error at line {line}, got {other:?}"),
    }
}

#[test]
fn the_small_model_parses_into_its_tables_and_maps() {
    let m = parse_str(SMALL).unwrap();
    assert_eq!(m.initial.labels, ["L", "\\dot h"]);
    assert_eq!(m.initial.parents, vec![vec![], vec![0]]);
    assert_eq!(m.initial.tables[0].as_ref().unwrap().counts, [3.0, 1.0]);
    assert_eq!(m.initial.tables[1].as_ref().unwrap().columns(), 2);
    let t = m.transition.as_ref().unwrap();
    assert_eq!(t.next, vec![None, Some(2)]);
    assert_eq!(t.network.parents[2], vec![0, 1]);
    assert!(t.network.tables[0].is_none() && t.network.tables[1].is_none());
    assert_eq!(t.network.tables[2].as_ref().unwrap().columns(), 6);
    assert_eq!(
        m.values[1],
        Values::intervals(vec![-2000.0, -250.0, 250.0, 2000.0])
    );
    assert_eq!(m.resample_rates, [0.0, 0.25]);
    assert_eq!(m.dynamic(), vec![1]);
    // Windows line ends read the same.
    assert_eq!(parse_str(&SMALL.replace('\n', "\r\n")).unwrap(), m);
}

#[test]
fn the_shipped_models_parse_with_the_shapes_the_matlab_code_expects() {
    let uncor = Builtin::Uncor.model().unwrap();
    assert_eq!(
        uncor.initial.labels,
        ["G", "A", "L", "v", "\\dot v", "\\dot h", "\\dot \\psi"]
    );
    assert_eq!(uncor.initial.bins, [4, 4, 4, 8, 5, 7, 7]);
    // Fully connected initial network: variable i has parents 0 … i−1.
    for (i, p) in uncor.initial.parents.iter().enumerate() {
        assert_eq!(*p, (0..i).collect::<Vec<_>>());
    }
    let t = uncor.transition.as_ref().unwrap();
    assert_eq!(
        t.next,
        vec![None, None, None, None, Some(7), Some(8), Some(9)]
    );
    // \dot v(t+1) given L, v, \dot v, \dot h, \dot psi; \dot h(t+1) given A, L, \dot v, \dot h, \dot psi.
    assert_eq!(t.network.parents[7], vec![2, 3, 4, 5, 6]);
    assert_eq!(t.network.parents[8], vec![1, 2, 4, 5, 6]);
    assert_eq!(t.network.parents[9], vec![2, 3, 4, 6]);
    assert_eq!(uncor.values[0], Values::Categorical);
    assert_eq!(
        uncor.values[2],
        Values::intervals(vec![500.0, 1200.0, 3000.0, 5000.0, 12500.0])
    );
    assert!(matches!(
        uncor.values[5],
        Values::Intervals {
            zero_bin: Some(3),
            ..
        }
    ));

    let glider = Builtin::Glider.model().unwrap();
    assert_eq!(
        glider.initial.labels,
        ["L", "v", "\\dot v", "\\dot h", "\\dot \\psi"]
    );
    let gt = glider.transition.as_ref().unwrap();
    // The glider's \dot v(t+1) depends on \dot h(t+1) and \dot psi(t+1) (a dynamic parent).
    assert_eq!(gt.network.parents[5], vec![0, 1, 2, 6, 7]);
    assert_eq!(gt.network.order.iter().position(|&v| v == 5).unwrap(), 7);

    let terminal = Builtin::Terminal.model().unwrap();
    assert!(terminal.transition.is_none());
    assert_eq!(terminal.initial.labels.len(), 15);
    assert_eq!(terminal.initial.bins[6], 36);
}

#[test]
fn malformed_text_is_an_error_naming_the_line_never_a_panic() {
    let cases: Vec<(String, usize, &str)> = vec![
        (
            SMALL.replace("# r_initial\n2 3", "# r_initial\n2 x"),
            7,
            "not a finite number",
        ),
        (
            SMALL.replace("# r_initial\n2 3", "# r_initial\n2 0"),
            7,
            "bins",
        ),
        (
            SMALL.replace("# r_initial\n2 3", "# r_initial\n2 3 4"),
            7,
            "expected 2",
        ),
        (
            SMALL.replace("3 1 1 2 0 5 1 1", "3 1 1 2 0 5 1"),
            9,
            "expected 8",
        ),
        (
            SMALL.replace("3 1 1 2 0 5 1 1", "3 1 1 2 0 -5 1 1"),
            9,
            "at least 0",
        ),
        (
            SMALL.replace("3 1 1 2 0 5 1 1", "3 1 1 2 0 inf 1 1"),
            9,
            "not a finite",
        ),
        (SMALL.replace("0 1\n0 0\n", "0 1\n1 0\n"), 3, "cycle"),
        (SMALL.replace("0 1\n0 0\n", "0 2\n0 0\n"), 4, "0 or 1"),
        (SMALL.replace("0 1\n0 0\n", "1 1\n0 0\n"), 4, "own parent"),
        (SMALL.replace("0 1\n0 0\n", "0 1\n"), 3, "expected 2"),
        (
            SMALL.replace("# boundaries", "# bounds"),
            20,
            "unknown section",
        ),
        (
            SMALL.replace("# resample_rates\n0 0.25", "# resample_rates\n0 1.5"),
            24,
            "0 to 1",
        ),
        (SMALL.replace("500 1200 3000", "500 1200"), 21, "expected 3"),
        (
            SMALL.replace("500 1200 3000", "500 3000 1200"),
            21,
            "increase",
        ),
        (
            SMALL.replace("\"L\", \"\\dot h\"\n", "\"L\", \"L\"\n"),
            2,
            "twice",
        ),
        (
            SMALL.replace("\"\\dot h(t+1)\"", "\"\\dot v(t+1)\""),
            11,
            "no `\\dot v(t)`",
        ),
        (SMALL.replace("2 3 3\n", "2 3 2\n"), 17, "bins"),
        (format!("junk\n{SMALL}"), 1, "before the first section"),
        (
            format!("{SMALL}# boundaries\n*\n*\n"),
            25,
            "second `# boundaries`",
        ),
        (
            SMALL.replace("# resample_rates\n0 0.25\n", ""),
            22,
            "ends without",
        ),
    ];
    for (text, line, needle) in cases {
        let msg = fails_at(&text, line);
        assert!(
            msg.contains(needle),
            "line {line}: `{msg}` lacks `{needle}`"
        );
    }
    // Transition sections come together.
    let without = SMALL.replace("# N_transition\n9 1 0 1 9 1 0 1 9 9 1 0 1 9 1 0 1 9\n", "");
    assert!(fails_at(&without, 10).contains("come together"));
    // A table whose size overflows is refused before anything is read.
    let huge = SMALL.replace("# r_initial\n2 3", "# r_initial\n1024 1024");
    assert!(fails_at(&huge, 9).contains("expected"));
}

#[test]
fn a_table_too_large_for_the_limit_is_refused_by_its_size() {
    // 8 variables of 1024 bins, each a parent of the last: 1024^8 counts.
    let n = 8;
    let mut t = String::from("# labels_initial\n");
    t += &(0..n)
        .map(|i| format!("\"x{i}\""))
        .collect::<Vec<_>>()
        .join(", ");
    t += "\n# G_initial\n";
    for i in 0..n {
        let row: Vec<&str> = (0..n)
            .map(|j| if j == n - 1 && i < n - 1 { "1" } else { "0" })
            .collect();
        t += &row.join(" ");
        t += "\n";
    }
    t += "# r_initial\n";
    t += &vec!["1024"; n].join(" ");
    t += "\n# N_initial\n1 2 3\n";
    let msg = fails_at(&t, 15);
    assert!(msg.contains("more than"), "{msg}");
}

#[test]
fn arbitrary_bytes_never_panic() {
    let mut rng = crate::rng::Rng::new(42);
    let pieces = [
        "# labels_initial\n",
        "# G_initial\n",
        "# r_initial\n",
        "# N_initial\n",
        "# boundaries\n",
        "# resample_rates\n",
        "\"a\", \"b\"\n",
        "0 1\n",
        "1 0\n",
        "2 2\n",
        "1 2 3 4\n",
        "*\n",
        "-1e400 nan\n",
        "# labels_transition\n",
        "\"a(t)\", \"a(t+1)\"\n",
    ];
    for _ in 0..2000 {
        let text: String = (0..rng.below(12))
            .map(|_| pieces[rng.below(pieces.len())])
            .collect();
        let _ = parse_str(&text);
    }
}
