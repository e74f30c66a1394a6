//! The design-change diff reads as the paper tells its steps: adding the coupler's weight (Sec. 4.3, first
//! step) changes only the q1 gravity term, and letting L3 differ from L1 brings in the velocity ratios.

use std::fs;
use std::path::Path;

fn model(name: &str) -> codegen::Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models").join(format!("{name}.toml"));
    let text = fs::read_to_string(&path).expect("shipped model exists");
    codegen::parse_model(&format!("models/{name}.toml"), &text).expect("shipped model is valid")
}

fn changed_lines(report: &str) -> Vec<&str> {
    report
        .lines()
        .filter(|l| l.starts_with("M[") || l.starts_with("h[") || l.starts_with("g[") || l.starts_with("B["))
        .collect()
}

#[test]
fn adding_the_coupler_weight_changes_only_g_q1() {
    let report = codegen::diff::diff(&model("exo_parallel"), &model("exo_parallel_coupler")).expect("both derive");
    assert_eq!(changed_lines(&report), vec!["g[q1]: + 2*l1*g*m2*cos(q1) [from coupler (added)]"], "{report}");
    assert!(report.contains("parameters: added m2"), "{report}");
}

#[test]
fn the_general_four_bar_brings_in_the_velocity_ratios() {
    let report = codegen::diff::diff(&model("exo_parallel_coupler"), &model("exo_four_bar")).expect("both derive");
    let lines = changed_lines(&report);
    assert!(lines.iter().any(|l| l.starts_with("M[q1, q1]") && l.contains("G[q3,q1]^2")), "{report}");
    assert!(lines.iter().any(|l| l.starts_with("g[q1]") && l.contains("G[q2,q1]")), "{report}");
    assert!(!lines.iter().any(|l| l.starts_with("M[q4, q4]") || l.starts_with("B[")), "{report}");
    assert!(report.contains("where G[q3,q1] =") && report.contains("where D1 ="), "{report}");
}

#[test]
fn a_model_against_itself_has_no_change() {
    let report = codegen::diff::diff(&model("exo_four_bar"), &model("exo_four_bar")).expect("derives");
    assert!(report.contains("no change in M, h, g or B"), "{report}");
}

fn text_of(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models").join(format!("{name}.toml"));
    fs::read_to_string(&path).expect("shipped model exists")
}

fn parse(label: &str, text: &str) -> codegen::Model {
    codegen::parse_model(label, text).unwrap_or_else(|e| panic!("{label} is valid: {e}"))
}

/// Replaces the whole word `from` (a name made of letters, digits and `_`) by `to`.
fn rename_word(text: &str, from: &str, to: &str) -> String {
    let word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find(from) {
        let before = rest[..at].chars().next_back();
        let after = rest[at + from.len()..].chars().next();
        out.push_str(&rest[..at]);
        if before.is_some_and(word) || after.is_some_and(word) {
            out.push_str(from);
        } else {
            out.push_str(to);
        }
        rest = &rest[at + from.len()..];
    }
    out.push_str(rest);
    out
}

/// The lines of one section of a plain report: from its heading to the next line that is not indented.
fn section<'a>(report: &'a str, heading: &str) -> Vec<&'a str> {
    report
        .lines()
        .skip_while(|l| !l.starts_with(heading))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .map(str::trim)
        .collect()
}

#[test]
fn an_unchanged_model_reports_no_change_and_is_unchanged() {
    for name in ["exo_parallel", "chain_6"] {
        let m = model(name);
        let outcome = codegen::diff::compare(&m, &m.file, &m, &m.file, codegen::diff::Format::Plain).expect("compares");
        assert!(!outcome.changed, "{}", outcome.report);
        assert!(outcome.report.contains("no change in M, h, g or B"), "{}", outcome.report);
        assert_eq!(section(&outcome.report, "bodies whose declaration changed"), vec!["none"], "{}", outcome.report);
        // The torque impact of no change is zero for every input.
        let impact: Vec<&str> = section(&outcome.report, "torque impact").into_iter().skip(3).collect();
        assert_eq!(impact.len(), m.parameter_sets.len() * m.inputs(), "{}", outcome.report);
        assert!(impact.iter().all(|l| l.matches(" 0 %").count() == 2), "{}", outcome.report);
    }
}

#[test]
fn renaming_a_parameter_changes_nothing_in_the_equations() {
    // exo_parallel is compared through its closed forms, chain_6 (past the expansion limit) numerically.
    for (name, param) in [("exo_parallel", "l4"), ("chain_6", "l4")] {
        let old = model(name);
        let new = parse(&format!("{name}.toml"), &rename_word(&text_of(name), param, "length4"));
        assert!(new.parameters.iter().any(|p| p.name == "length4"));
        let outcome = codegen::diff::compare(&old, "old", &new, "new", codegen::diff::Format::Plain).expect("compares");
        let report = &outcome.report;
        assert!(!outcome.changed, "{report}");
        assert!(report.contains("parameters: renamed l4 to length4"), "{report}");
        assert!(report.contains("no change in M, h, g or B"), "{report}");
        assert_eq!(section(report, "bodies whose declaration changed"), vec!["none"], "{report}");
    }
}

/// chain_8 with every joint placed by `origin` (measured from the parent's joint, the URDF convention) instead of
/// `joint_position` (from the parent's centre of mass): the same mechanism.
fn chain_with_origins() -> String {
    let mut text =
        text_of("chain_8").replace("joint_position = [\"0\", \"0\", \"0\"]", "origin = [\"0\", \"0\", \"0\"]");
    for k in 1..8 {
        text = text.replace(
            &format!("joint_position = [\"0\", \"-l{k}\", \"0\"]"),
            &format!("origin = [\"0\", \"-2*l{k}\", \"0\"]"),
        );
    }
    assert!(!text.contains("joint_position"));
    text
}

const LINK4_COM: &str = "centre_of_mass = [\"0\", \"-l4\", \"0\"]";
const LINK4_COM_MOVED: &str = "centre_of_mass = [\"0.01\", \"-l4\", \"0\"]";

#[test]
fn a_centre_of_mass_edit_in_a_chain_with_joint_frames_changes_that_body_only() {
    let text = chain_with_origins();
    let old = parse("chain_8.toml", &text);
    // The two declarations describe one mechanism: no change against the shipped chain.
    let shipped = model("chain_8");
    let same =
        codegen::diff::compare(&shipped, "shipped", &old, "origins", codegen::diff::Format::Plain).expect("compares");
    assert!(!same.changed, "{}", same.report);
    assert_eq!(text.matches(LINK4_COM).count(), 1);
    let new = parse("chain_8.toml", &text.replace(LINK4_COM, LINK4_COM_MOVED));
    let outcome = codegen::diff::compare(&old, "old", &new, "new", codegen::diff::Format::Plain).expect("compares");
    let report = &outcome.report;
    assert!(outcome.changed, "{report}");
    let declared = section(report, "bodies whose declaration changed");
    assert_eq!(declared[0], "link4 (changed)", "{report}");
    assert!(declared[1].starts_with("centre_of_mass: was [0, -l4, 0], is [0.01, -l4, 0]"), "{report}");
    assert_eq!(declared.iter().filter(|l| l.starts_with("link")).count(), 1, "{report}");
    assert_eq!(section(report, "bodies whose share C_kᵀ f_k changed only through them"), vec!["none"], "{report}");
    let lines = changed_lines(report);
    assert!(!lines.is_empty(), "{report}");
    assert!(lines.iter().all(|l| l.ends_with("[from link4 (changed)]")), "{report}");
    // Link 4 turns with q1 to q4 only: M[q5, q5] and the rows of q5 to q8 in M do not change, and B never does.
    assert!(!lines.iter().any(|l| l.starts_with("M[q5") || l.starts_with("B[")), "{report}");
    assert!(lines.iter().any(|l| l.starts_with("M[q1, q1]")), "{report}");
}

#[test]
fn the_same_edit_with_joint_positions_moves_the_bodies_beyond() {
    let text = text_of("chain_6");
    let new = parse("chain_6.toml", &text.replace(LINK4_COM, LINK4_COM_MOVED));
    let outcome =
        codegen::diff::compare(&model("chain_6"), "old", &new, "new", codegen::diff::Format::Plain).expect("compares");
    let report = &outcome.report;
    let declared = section(report, "bodies whose declaration changed");
    assert_eq!(declared[0], "link4 (changed)", "{report}");
    let through = section(report, "bodies whose share C_kᵀ f_k changed only through them");
    assert!(through[0].starts_with("link5: centre of mass by up to") && through[1].starts_with("link6:"), "{report}");
    // The report fits on a screen, and names the size of every changed entry.
    assert!(report.lines().count() <= 60, "{report}");
    assert!(report.lines().all(|l| l.chars().count() <= 200), "{report}");
    assert!(changed_lines(report).iter().all(|l| l.contains("moves by up to")), "{report}");
}

#[test]
fn a_change_of_the_loop_geometry_is_reported_through_the_velocity_ratios() {
    // The coupler joint moves along link 1: 2*l1 becomes l1 + l5, with l5 = l1 in every set (the assembly pose
    // still closes), so G[q3,q1] and G[q2,q1] change their definitions.
    let text = text_of("exo_four_bar");
    let lhs = "lhs = \"2*l1*[cos(q1), sin(q1)]\"";
    assert_eq!(text.matches(lhs).count(), 1);
    let new_text = text
        .replace(lhs, "lhs = \"(l1 + l5)*[cos(q1), sin(q1)]\"")
        .replace(
            "[[parameters]]\nname = \"l2\"",
            "[[parameters]]\nname = \"l5\"\nunit = \"m\"\n\n[[parameters]]\nname = \"l2\"",
        )
        .replace("l1 = 0.09,", "l1 = 0.09, l5 = 0.09,");
    let new = parse("exo_four_bar.toml", &new_text);
    let outcome = codegen::diff::compare(&model("exo_four_bar"), "old", &new, "new", codegen::diff::Format::Plain)
        .expect("compares");
    let report = &outcome.report;
    assert!(outcome.changed, "{report}");
    assert!(report.lines().any(|l| l.starts_with("G[q3,q1] changed: was ") && l.contains("l5")), "{report}");
    assert!(report.lines().any(|l| l.starts_with("G[q2,q1] changed: was ")), "{report}");
    // No body's declaration changed; every body's share changed through the ratios.
    assert_eq!(section(report, "bodies whose declaration changed"), vec!["none"], "{report}");
    // With l5 = l1 the numbers are those of the old model: the change is in the form only.
    let impact: Vec<&str> = section(report, "torque impact").into_iter().skip(3).collect();
    assert!(
        !impact.is_empty() && impact.iter().all(|l| l.matches(" 0 %").count() == 2 || l.contains("e-")),
        "{report}"
    );
}

#[test]
fn the_markdown_report_has_headings_code_spans_and_a_table() {
    let outcome = codegen::diff::compare(
        &model("exo_parallel"),
        "a",
        &model("exo_parallel_coupler"),
        "b",
        codegen::diff::Format::Markdown,
    )
    .expect("compares");
    let report = &outcome.report;
    assert!(report.starts_with("## diff exo_parallel (a) -> exo_parallel_coupler (b)"), "{report}");
    assert!(report.contains("- `g[q1]: + 2*l1*g*m2*cos(q1)` [from coupler (added)]"), "{report}");
    assert!(report.contains("| parameter set | input | peak before |"), "{report}");
    assert!(report.contains("### torque impact\n\n- along the paper's Sec. 5.1 motion"), "{report}");
}

/// The text blocks of the README's diff section that start with `diff <old> (`, in order.
fn readme_reports() -> Vec<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md");
    let readme = fs::read_to_string(path).expect("README exists");
    let section = readme.split("## Comparing two designs").nth(1).expect("the diff section");
    let section = section.split("\n## ").next().unwrap_or_default();
    section
        .split("```text\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .filter(|b| b.starts_with("diff "))
        .map(str::to_string)
        .collect()
}

#[test]
fn the_readme_examples_are_what_diff_prints() {
    let blocks = readme_reports();
    assert!(blocks.len() >= 2, "the README's diff section shows its examples");
    let coupler = codegen::diff::diff(&model("exo_parallel"), &model("exo_parallel_coupler")).expect("both derive");
    assert_eq!(blocks[0], coupler);
    // The second example: link 3's centre of mass moved from l1 to a new parameter l3 = 0.1.
    let text = text_of("exo_parallel")
        .replace("position = [\"l1*cos(q3)\", \"l1*sin(q3)\"]", "position = [\"l3*cos(q3)\", \"l3*sin(q3)\"]")
        .replace(
            "[[parameters]]\nname = \"m4\"",
            "[[parameters]]\nname = \"l3\"\nunit = \"m\"\n\n[[parameters]]\nname = \"m4\"",
        )
        .replace("l1 = 0.09,", "l1 = 0.09, l3 = 0.1,");
    let new = parse("models/exo_parallel.toml", &text);
    let old = model("exo_parallel");
    let moved =
        codegen::diff::diff_labelled(&old, "models/exo_parallel.toml at HEAD", &new, "models/exo_parallel.toml")
            .expect("both derive");
    assert_eq!(blocks[1], moved);
}

#[test]
fn a_longer_thigh_of_the_whole_exoskeleton_is_compared_numerically_with_its_loops_closed() {
    // etmicae has four dependent coordinates, past the symbolic closure, so its loops are closed at run time and
    // it is compared numerically. Each subject's thigh (`lt`, hip to knee) becomes 2 cm longer.
    let text = text_of("etmicae");
    let mut new_text = String::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find(" lt = ") {
        let (head, tail) = rest.split_at(at + " lt = ".len());
        let end = tail.find(',').expect("a value in a set");
        let value: f64 = tail[..end].parse().expect("a number");
        new_text.push_str(head);
        new_text.push_str(&format!("{}", value + 0.02));
        rest = &tail[end..];
    }
    new_text.push_str(rest);
    assert_ne!(new_text, text, "the sets give lt");
    let new = parse("etmicae.toml", &new_text);
    let outcome =
        codegen::diff::compare(&model("etmicae"), "old", &new, "new", codegen::diff::Format::Plain).expect("compares");
    let report = &outcome.report;
    assert!(outcome.changed, "{report}");
    assert!(report.lines().any(|l| l.starts_with("parameter values: lt in subject_")), "{report}");
    assert_eq!(section(report, "bodies whose declaration changed"), vec!["none"], "{report}");
    // The shanks hang below the knees, so they and everything below them move; the thighs themselves do not.
    let moved = section(report, "bodies whose share C_kᵀ f_k changed only through them").join("\n");
    assert!(moved.contains("shank_r") && moved.contains("shank_l") && !moved.contains("thigh"), "{report}");
    assert!(report.lines().any(|l| l.starts_with("M[qr4, qr4]: moves by up to")), "{report}");
    assert!(!section(report, "torque impact").is_empty(), "{report}");
}
