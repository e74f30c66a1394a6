//! The scaling family of the performance benchmarks: `models/chain_<N>.toml`, an N-link spatial chain written
//! by `cargo xtask chains`, so that the committed files and the generator that wrote them cannot drift apart.
//!
//! Joint i turns body i relative to body i − 1 (the ground for i = 1) by q_i, about the parent frame's z axis for
//! odd i and its x axis for even i. Body i's centre of mass lies l_i along its own −y axis from joint i, and
//! joint i + 1 lies 2 l_i along it. Gravity is −g along the world y axis; torque tau_i drives joint i. The
//! files use the tree form of the model format (`parent`, `joint`, `joint_position`, `centre_of_mass`).

use std::fmt::Write;

/// The chain lengths that are shipped in `models/`.
pub const SHIPPED: [usize; 5] = [2, 4, 6, 8, 12];

fn axis(i: usize) -> &'static str {
    if i % 2 == 1 {
        "z"
    } else {
        "x"
    }
}

/// The text of `models/chain_<n>.toml`.
pub fn chain_model(n: usize) -> String {
    let mut s = String::new();
    let w = &mut s;
    // Writing to a String cannot fail, so the results of writeln! are discarded below.
    let _ = writeln!(w, "# An {n}-link spatial chain on a fixed base: the scaling family of docs/performance.md.");
    let _ = writeln!(w, "# Written by `cargo xtask chains`; edit xtask/src/chains.rs instead of this file.");
    let _ = writeln!(w);
    let _ = writeln!(w, "[model]\nname = \"chain_{n}\"");
    let _ = writeln!(
        w,
        "description = \"Spatial chain of {n} links with revolute joints alternating about z and x, for the benchmarks.\""
    );
    for i in 1..=n {
        let parent = if i == 1 { "the ground".to_string() } else { format!("link {}", i - 1) };
        let _ = writeln!(w, "\n[[coordinates]]\nname = \"q{i}\"\nmeaning = \"angle of link {i} relative to {parent}, about the parent's {} axis\"", axis(i));
    }
    let params: [(&str, &str, &str); 5] = [
        ("m", "kg", "mass of link"),
        ("l", "m", "distance from the joint to the centre of mass (half the length) of link"),
        ("ixx", "kg m^2", "moment of inertia about the body x axis, at the centre of mass, of link"),
        ("iyy", "kg m^2", "moment of inertia about the body y axis, at the centre of mass, of link"),
        ("izz", "kg m^2", "moment of inertia about the body z axis, at the centre of mass, of link"),
    ];
    for (p, unit, meaning) in params {
        for i in 1..=n {
            let _ = writeln!(w, "\n[[parameters]]\nname = \"{p}{i}\"\nunit = \"{unit}\"\nmeaning = \"{meaning} {i}\"");
        }
    }
    let _ = writeln!(w, "\n[[parameters]]\nname = \"g\"\nunit = \"m/s^2\"\nmeaning = \"gravitational acceleration\"");
    // The values the peer benchmarks use too (benchmarks/peers/README.md).
    let mut values = Vec::new();
    for i in 1..=n {
        let x = i as f64;
        values.push(format!("m{i} = {}", fmt(1.0 + 0.1 * x)));
        values.push(format!("l{i} = {}", fmt(0.2 + 0.01 * x)));
        values.push(format!("ixx{i} = {}", fmt(0.02 + 0.002 * x)));
        values.push(format!("iyy{i} = {}", fmt(0.01 + 0.001 * x)));
        values.push(format!("izz{i} = {}", fmt(0.025 + 0.002 * x)));
    }
    values.push("g = 9.81".to_string());
    let _ = writeln!(
        w,
        "\n[[parameter_sets]]\nname = \"benchmark\"\ndescription = \"m_i = 1 + 0.1 i, l_i = 0.2 + 0.01 i, ixx_i = 0.02 + 0.002 i, iyy_i = 0.01 + 0.001 i, izz_i = 0.025 + 0.002 i\"\nvalues = {{ {} }}",
        values.join(", ")
    );
    let _ = writeln!(w, "\n[gravity]\nvector = [\"0\", \"-g\", \"0\"]");
    // Tree form: each link hangs from the previous one by its joint (docs/model-format.md).
    for i in 1..=n {
        let (parent, joint_position) = if i == 1 {
            ("ground".to_string(), "[\"0\", \"0\", \"0\"]".to_string())
        } else {
            (format!("link{}", i - 1), format!("[\"0\", \"-l{}\", \"0\"]", i - 1))
        };
        let _ = writeln!(
            w,
            "\n[[bodies]]\nname = \"link{i}\"\nmotion = \"spatial\"\nmass = \"m{i}\"\ninertia = [\"ixx{i}\", \"iyy{i}\", \"izz{i}\"]\nparent = \"{parent}\"\njoint = \"R{}(q{i})\"\njoint_position = {joint_position}\ncentre_of_mass = [\"0\", \"-l{i}\", \"0\"]",
            axis(i)
        );
    }
    for i in 1..=n {
        let reaction = if i == 1 { "ground".to_string() } else { format!("link{}", i - 1) };
        let ax = if i % 2 == 1 { "[\"0\", \"0\", \"1\"]" } else { "[\"1\", \"0\", \"0\"]" };
        let _ = writeln!(w, "\n[[torques]]\nname = \"tau{i}\"\non = \"link{i}\"\naxis = {ax}\nframe = \"body\"\nreaction = \"{reaction}\"");
    }
    s
}

/// A parameter value as the shortest decimal that reads back to the same f64.
fn fmt(x: f64) -> String {
    let r = (x * 1e6).round() / 1e6;
    format!("{r}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_chain_files_are_what_the_generator_writes() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        for n in SHIPPED {
            let path = root.join(format!("models/chain_{n}.toml"));
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            assert!(text == chain_model(n), "{} is stale: run `cargo xtask chains`", path.display());
        }
    }

    #[test]
    fn chain_links_hang_from_each_other() {
        let t = chain_model(3);
        assert!(t.contains("name = \"link3\"\nmotion = \"spatial\"\nmass = \"m3\"\ninertia = [\"ixx3\", \"iyy3\", \"izz3\"]\nparent = \"link2\"\njoint = \"Rz(q3)\"\njoint_position = [\"0\", \"-l2\", \"0\"]\ncentre_of_mass = [\"0\", \"-l3\", \"0\"]"));
        assert!(t.contains("parent = \"ground\"\njoint = \"Rz(q1)\""));
        assert!(t.contains("joint = \"Rx(q2)\""));
    }
}
