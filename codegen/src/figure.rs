//! A picture of a model: the mechanism at its reference pose in three orthographic views, as an SVG file.
//!
//! The pose is q = 0 for an open model and the `[assembly]` pose, closed by Newton's method, for a model with
//! loops; the parameters are the first parameter set's (every parameter 1 for a model without one). Each
//! body's centre of mass is a dot with the body's name. A tree-form body gets its joint from `Body::joint`: a
//! small circle with a tick along the joint axis, and segments from the parent's centre of mass to the joint
//! and from the joint to the body's. For a body declared in world form the model names no joint, so the
//! figure looks for one: a point of the body and a point of another body (or of the ground) that coincide at
//! the reference pose and at six poses around it, while the two bodies turn relative to each other. Such a
//! point is drawn as a joint too, joined to both centres of mass. Force points are joined to their body's
//! centre of mass. Numbers are written with two decimals, so the bytes are a function of the model only.

use std::fmt::Write;

use crate::closure::Closure;
use crate::expr::Sym;
use crate::model::Model;
use crate::render::header;

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

/// The position and rotation of every body at one pose.
#[derive(Clone, Debug)]
struct Pose {
    position: Vec<V3>,
    rotation: Vec<M3>,
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn mat_vec(m: &M3, v: V3) -> V3 {
    std::array::from_fn(|i| (0..3).map(|j| m[i][j] * v[j]).sum())
}

fn norm(v: V3) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Every body's position and rotation at `q`, with parameter values `params`.
fn pose(model: &Model, params: &[f64], q: &[f64]) -> Pose {
    let value = |s: Sym| match s {
        Sym::Param(i) => params.get(i).copied().unwrap_or(0.0),
        Sym::Coord(i) => q.get(i).copied().unwrap_or(0.0),
        _ => 0.0,
    };
    let position = model
        .bodies
        .iter()
        .map(|b| std::array::from_fn(|i| b.position.get(i).map_or(0.0, |e| e.eval(&value))))
        .collect();
    let rotation = model.bodies.iter().map(|b| b.rotation.clone().map(|row| row.map(|e| e.eval(&value)))).collect();
    Pose { position, rotation }
}

/// The parameter values the figure uses and the set they come from.
fn parameters(model: &Model) -> (Vec<f64>, Option<&str>) {
    match model.parameter_sets.first() {
        Some(s) => (s.values.clone(), Some(s.name.as_str())),
        None => (vec![1.0; model.parameters.len()], None),
    }
}

/// The reference pose: q = 0, or the assembly pose with its loops closed.
fn reference(model: &Model, closure: Option<&Closure>, params: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    if let Some(a) = &model.assembly {
        for (x, v) in q.iter_mut().zip(&a.values) {
            *x = v.unwrap_or(0.0);
        }
    }
    match closure {
        Some(c) if !model.dependent_coordinates().is_empty() => c.assemble(model, params, q.clone()).unwrap_or(q),
        _ => q,
    }
}

/// Six poses around the reference, deterministic, with the loops closed where the model has them.
fn nearby(model: &Model, closure: Option<&Closure>, params: &[f64], q0: &[f64]) -> Vec<Vec<f64>> {
    let mut state = 0x5EED_F16E_u64;
    let loops = !model.dependent_coordinates().is_empty();
    (0..12)
        .filter_map(|_| {
            let mut q = q0.to_vec();
            for i in model.independent() {
                q[i] += 0.6 * (crate::closure::next(&mut state) - 0.5);
            }
            match closure {
                Some(c) if loops => c.assemble(model, params, q),
                _ if loops => None,
                _ => Some(q),
            }
        })
        .take(6)
        .collect()
}

/// A point that body `k` (a world-form body) and body `j` (`None`: the ground) share at every pose in `poses`
/// while they turn relative to each other, in frame 0 at the first pose.
fn shared_point(poses: &[Pose], k: usize, j: Option<usize>) -> Option<V3> {
    let identity: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let frame = |p: &Pose, b: Option<usize>| match b {
        Some(b) => (p.position[b], p.rotation[b]),
        None => ([0.0; 3], identity),
    };
    // The relative rotation must change, or the bodies move as one (or translate) and share no joint.
    let relative = |p: &Pose| {
        let ((_, rk), (_, rj)) = (frame(p, Some(k)), frame(p, j));
        let m: M3 = std::array::from_fn(|a| std::array::from_fn(|b| (0..3).map(|c| rj[c][a] * rk[c][b]).sum()));
        m
    };
    let r0 = relative(&poses[0]);
    let turns = poses.iter().any(|p| {
        let r = relative(p);
        (0..3).any(|a| (0..3).any(|b| (r[a][b] - r0[a][b]).abs() > 1e-6))
    });
    if !turns || poses.len() < 3 {
        return None;
    }
    // p_k + R_k x_k = p_j + R_j x_j at every pose: least squares in (x_k, x_j), with a small ridge so that a
    // shared axis gives the point of it nearest both bodies' centres of mass.
    let mut rows: Vec<([f64; 6], f64)> = Vec::new();
    for p in poses {
        let ((pk, rk), (pj, rj)) = (frame(p, Some(k)), frame(p, j));
        rows.extend((0..3).map(|a| {
            let row: [f64; 6] = std::array::from_fn(|c| if c < 3 { rk[a][c] } else { -rj[a][c - 3] });
            (row, pj[a] - pk[a])
        }));
    }
    let scale = rows.iter().map(|(_, b)| b.abs()).fold(1e-3, f64::max);
    let mut normal = vec![vec![0.0; 6]; 6];
    let mut rhs = vec![0.0; 6];
    for (row, b) in &rows {
        for ((n, r), ra) in normal.iter_mut().zip(rhs.iter_mut()).zip(row) {
            *r += ra * b;
            for (x, rc) in n.iter_mut().zip(row) {
                *x += ra * rc;
            }
        }
    }
    for (a, r) in normal.iter_mut().enumerate() {
        r[a] += 1e-10;
    }
    let x = crate::closure::solve(normal, rhs)?;
    let worst = rows.iter().map(|(row, b)| (row.iter().zip(&x).map(|(r, x)| r * x).sum::<f64>() - b).abs());
    if worst.fold(0.0, f64::max) > 1e-7 * scale {
        return None;
    }
    let (pk, rk) = frame(&poses[0], Some(k));
    Some(add(pk, mat_vec(&rk, [x[0], x[1], x[2]])))
}

/// Whether `point` (in frame 0 at the first pose) is a point of body `k` and of body `j` (`None`: the ground)
/// at every pose in `poses`.
fn shares(poses: &[Pose], k: usize, j: Option<usize>, point: V3) -> bool {
    let identity: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let frame = |p: &Pose, b: Option<usize>| match b {
        Some(b) => (p.position[b], p.rotation[b]),
        None => ([0.0; 3], identity),
    };
    let local = |p: &Pose, b: Option<usize>| {
        let (o, r) = frame(p, b);
        let d = sub(point, o);
        let x: V3 = std::array::from_fn(|a| (0..3).map(|c| r[c][a] * d[c]).sum());
        x
    };
    let (xk, xj) = (local(&poses[0], Some(k)), local(&poses[0], j));
    let scale = 1.0 + norm(point);
    poses.iter().all(|p| {
        let ((pk, rk), (pj, rj)) = (frame(p, Some(k)), frame(p, j));
        norm(sub(add(pk, mat_vec(&rk, xk)), add(pj, mat_vec(&rj, xj)))) < 1e-7 * scale
    })
}

/// What the figure draws, in frame 0.
#[derive(Default)]
struct Scene {
    /// Segments from point to point.
    segments: Vec<(V3, V3)>,
    /// Joints, with their axis (a unit vector) where the model gives one.
    joints: Vec<(V3, Option<V3>)>,
    /// Centres of mass, with the body's name.
    centres: Vec<(V3, String)>,
    /// Points where constant forces act.
    forces: Vec<V3>,
}

/// Whether bodies `a` and `b` (`None`: the ground) are joined through the pairs in `links`.
fn connected(links: &[(Option<usize>, Option<usize>)], a: Option<usize>, b: Option<usize>) -> bool {
    let mut reached = vec![a];
    let mut grew = true;
    while grew {
        grew = false;
        for &(x, y) in links {
            for (from, to) in [(x, y), (y, x)] {
                if reached.contains(&from) && !reached.contains(&to) {
                    reached.push(to);
                    grew = true;
                }
            }
        }
    }
    reached.contains(&b)
}

fn scene(model: &Model, closure: Option<&Closure>, params: &[f64]) -> Scene {
    let q0 = reference(model, closure, params);
    let at = pose(model, params, &q0);
    let mut s = Scene::default();
    // The bodies (`None`: the ground) at each joint of `s.joints`, and the pairs joined so far.
    let mut attached: Vec<Vec<Option<usize>>> = Vec::new();
    let mut links: Vec<(Option<usize>, Option<usize>)> = Vec::new();
    let world_form: Vec<usize> = (0..model.bodies.len()).filter(|&k| model.bodies[k].joint.is_none()).collect();
    let poses: Vec<Pose> = if world_form.is_empty() {
        Vec::new()
    } else {
        std::iter::once(at.clone())
            .chain(nearby(model, closure, params, &q0).iter().map(|q| pose(model, params, q)))
            .collect()
    };
    for (k, b) in model.bodies.iter().enumerate() {
        let centre = at.position[k];
        if let Some(joint) = &b.joint {
            let value = |sym: Sym| match sym {
                Sym::Param(i) => params.get(i).copied().unwrap_or(0.0),
                Sym::Coord(i) => q0.get(i).copied().unwrap_or(0.0),
                _ => 0.0,
            };
            // The joint origin in frame 0, and the joint axis turned from the body's joint frame into frame 0.
            let place: V3 = std::array::from_fn(|i| joint.frame_origin.get(i).map_or(0.0, |e| e.eval(&value)));
            let local: V3 = joint.axis.clone().map(|e| e.eval(&value));
            let origin = joint.parent.map_or([0.0; 3], |p| at.position[p]);
            if joint.parent.is_some() {
                s.segments.push((origin, place));
            }
            s.segments.push((place, centre));
            let axis = (joint.kind != crate::model::JointKind::Fixed).then(|| mat_vec(&at.rotation[k], local));
            s.joints.push((place, axis));
            attached.push(vec![joint.parent, Some(k)]);
            links.push((joint.parent, Some(k)));
        }
        s.centres.push((centre, b.name.clone()));
    }
    // Joints that world-form bodies share with earlier bodies or with the ground. A joint already drawn that
    // a pair shares too (a point of their common axis) is preferred to a new point of that axis, and a pair is
    // not joined at a joint where the body already reaches, through drawn joints, another body that shares it
    // (so that a body hanging from a link is not also drawn joined to everything fixed to that link).
    for &k in &world_form {
        for j in std::iter::once(None).chain((0..model.bodies.len()).filter(|&j| j != k).map(Some)) {
            if j.is_some_and(|j| j > k && world_form.contains(&j)) {
                continue;
            }
            let index = match (0..s.joints.len()).find(|&i| shares(&poses, k, j, s.joints[i].0)) {
                Some(i) => {
                    let point = s.joints[i].0;
                    let redundant = attached[i].iter().any(|&o| {
                        o != Some(k) && o != j && connected(&links, Some(k), o) && shares(&poses, k, o, point)
                    });
                    if redundant {
                        continue;
                    }
                    i
                }
                None => match shared_point(&poses, k, j) {
                    Some(point) => {
                        s.joints.push((point, None));
                        attached.push(Vec::new());
                        s.joints.len() - 1
                    }
                    None => continue,
                },
            };
            let point = s.joints[index].0;
            for (body, end) in std::iter::once((Some(k), at.position[k])).chain(j.map(|j| (Some(j), at.position[j]))) {
                let same = |(a, b): &(V3, V3)| norm(sub(*a, end)) + norm(sub(*b, point)) < 1e-9;
                if !s.segments.iter().any(same) {
                    s.segments.push((end, point));
                }
                if !attached[index].contains(&body) {
                    attached[index].push(body);
                }
            }
            if j.is_none() && !attached[index].contains(&None) {
                attached[index].push(None);
            }
            links.push((Some(k), j));
        }
    }
    for f in &model.forces {
        let value = |sym: Sym| match sym {
            Sym::Param(i) => params.get(i).copied().unwrap_or(0.0),
            _ => 0.0,
        };
        let mut local = [0.0; 3];
        for (x, e) in local.iter_mut().zip(&f.point) {
            *x = e.eval(&value);
        }
        let point = add(at.position[f.body], mat_vec(&at.rotation[f.body], local));
        if norm(local) > 1e-9 {
            s.segments.push((at.position[f.body], point));
        }
        s.forces.push(point);
    }
    s
}

/// A number with two decimals, never `-0.00`.
fn num(x: f64) -> String {
    let t = format!("{x:.2}");
    if t == "-0.00" {
        "0.00".to_string()
    } else {
        t
    }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The SVG file of a model at its reference pose; `closure` closes the loops of a model that has them.
pub fn figure(model: &Model, closure: Option<&Closure>) -> String {
    let (params, set) = parameters(model);
    let s = scene(model, closure, &params);
    let mut points: Vec<V3> = vec![[0.0; 3]];
    points.extend(s.segments.iter().flat_map(|(a, b)| [*a, *b]));
    points.extend(s.joints.iter().map(|j| j.0));
    points.extend(s.centres.iter().map(|c| c.0));
    points.extend(s.forces.iter().copied());
    let finite = |p: &V3| p.iter().all(|x| x.is_finite());
    let lo: V3 =
        std::array::from_fn(|i| points.iter().filter(|p| finite(p)).map(|p| p[i]).fold(f64::INFINITY, f64::min));
    let hi: V3 =
        std::array::from_fn(|i| points.iter().filter(|p| finite(p)).map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max));
    let extent = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max).max(1e-3);
    let mid: V3 = std::array::from_fn(|i| (lo[i] + hi[i]) / 2.0);

    const PANEL: f64 = 260.0;
    const MARGIN: f64 = 40.0;
    const TOP: f64 = 64.0;
    let scale = (PANEL - 2.0 * MARGIN) / extent;
    let width = 3.0 * PANEL + 20.0;
    let numbered = s.centres.len() > LABELLED_BODIES;
    let legend = if numbered { legend_lines(&s.centres, width - 20.0) } else { Vec::new() };
    let height = TOP + PANEL + 24.0 + 14.0 * legend.len() as f64;
    let mut o = String::new();
    let _ = writeln!(o, "<!-- {} -->", header(&model.file));
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="11">"#,
        w = num(width),
        h = num(height)
    );
    let pose_text = if model.dependent_coordinates().is_empty() && model.assembly.is_none() {
        "q = 0".to_string()
    } else {
        "the [assembly] pose, with the loops closed".to_string()
    };
    let params_text = match set {
        Some(n) => format!("parameters of the set `{n}`"),
        None => "every parameter 1 (the model has no parameter set)".to_string(),
    };
    let _ = writeln!(o, r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##, num(width), num(height));
    let lines = [
        (18, "font-size=\"13\" font-weight=\"bold\"", format!("{} at its reference pose", model.name)),
        (34, "fill=\"#333333\"", format!("pose: {pose_text}; {params_text}")),
        (
            50,
            "fill=\"#555555\"",
            "dots: centres of mass; circles: joints (blue tick: joint axis); squares: force points; +: origin of \
             frame 0; one scale for all views"
                .to_string(),
        ),
    ];
    for (y, style, text) in lines {
        let _ = writeln!(o, r#"<text x="10" y="{y}" {style}>{}</text>"#, escape(&text));
    }
    // (title, horizontal axis, vertical axis) of each view.
    let views = [("front", 0, 2, "x", "z"), ("side", 1, 2, "y", "z"), ("top", 0, 1, "x", "y")];
    for (v, (title, h, vert, hn, vn)) in views.iter().enumerate() {
        let x0 = 10.0 + v as f64 * PANEL;
        let (cx, cy) = (x0 + PANEL / 2.0, TOP + PANEL / 2.0);
        let map = |p: V3| (cx + (p[*h] - mid[*h]) * scale, cy - (p[*vert] - mid[*vert]) * scale);
        let _ = writeln!(o, "<g>");
        let _ = writeln!(
            o,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#bbbbbb"/>"##,
            num(x0 + 4.0),
            num(TOP),
            num(PANEL - 8.0),
            num(PANEL)
        );
        let _ = writeln!(
            o,
            r##"<text x="{}" y="{}" fill="#333333">{title} view ({hn}–{vn})</text>"##,
            num(x0 + 10.0),
            num(TOP + 14.0)
        );
        // Axis arrows in the lower left corner.
        let (ax, ay) = (x0 + 16.0, TOP + PANEL - 14.0);
        let _ = writeln!(
            o,
            r##"<path d="M {a} {b} L {c} {b} M {d} {e} L {c} {b} L {d} {f} M {a} {b} L {a} {g} M {h} {i} L {a} {g} L {j} {i}" fill="none" stroke="#777777"/>"##,
            a = num(ax),
            b = num(ay),
            c = num(ax + 28.0),
            d = num(ax + 24.0),
            e = num(ay - 3.0),
            f = num(ay + 3.0),
            g = num(ay - 28.0),
            h = num(ax - 3.0),
            i = num(ay - 24.0),
            j = num(ax + 3.0)
        );
        let _ = writeln!(o, r##"<text x="{}" y="{}" fill="#777777">{hn}</text>"##, num(ax + 31.0), num(ay + 4.0));
        let _ = writeln!(o, r##"<text x="{}" y="{}" fill="#777777">{vn}</text>"##, num(ax - 3.0), num(ay - 31.0));
        let (ox, oy) = map([0.0; 3]);
        let _ = writeln!(
            o,
            r##"<path d="M {} {} L {} {} M {} {} L {} {}" stroke="#999999"/>"##,
            num(ox - 6.0),
            num(oy),
            num(ox + 6.0),
            num(oy),
            num(ox),
            num(oy - 6.0),
            num(ox),
            num(oy + 6.0)
        );
        for (a, b) in &s.segments {
            let ((x1, y1), (x2, y2)) = (map(*a), map(*b));
            let _ = writeln!(
                o,
                r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#333333" stroke-width="2" stroke-linecap="round"/>"##,
                num(x1),
                num(y1),
                num(x2),
                num(y2)
            );
        }
        for (p, axis) in &s.joints {
            let (x, y) = map(*p);
            if let Some(a) = axis {
                let (dx, dy) = (a[*h] * 18.0, -a[*vert] * 18.0);
                if dx.abs() + dy.abs() > 1.0 {
                    let _ = writeln!(
                        o,
                        r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#1f5fbf" stroke-width="2"/>"##,
                        num(x - dx),
                        num(y - dy),
                        num(x + dx),
                        num(y + dy)
                    );
                } else {
                    // The axis points out of the view: a dot in the circle.
                    let _ = writeln!(o, r##"<circle cx="{}" cy="{}" r="1.5" fill="#1f5fbf"/>"##, num(x), num(y));
                }
            }
            let _ = writeln!(
                o,
                r##"<circle cx="{}" cy="{}" r="5" fill="none" stroke="#1f5fbf" stroke-width="1.5"/>"##,
                num(x),
                num(y)
            );
        }
        for p in &s.forces {
            let (x, y) = map(*p);
            let _ = writeln!(
                o,
                r##"<rect x="{}" y="{}" width="6" height="6" fill="#bf5f1f"/>"##,
                num(x - 3.0),
                num(y - 3.0)
            );
        }
        // Each label goes to the first free place around its dot, inside the panel; a model with many bodies is
        // labelled by numbers, listed under the views, so that names never pile up.
        let panel = (x0 + 6.0, TOP + 20.0, x0 + PANEL - 6.0, TOP + PANEL - 2.0);
        let mut placed: Vec<(f64, f64, f64, f64)> = Vec::new();
        for (k, (p, name)) in s.centres.iter().enumerate() {
            let (x, y) = map(*p);
            let _ = writeln!(o, r##"<circle cx="{}" cy="{}" r="4" fill="#c0392b"/>"##, num(x), num(y));
            let text = if numbered { (k + 1).to_string() } else { name.clone() };
            if let Some((lx, ly)) = label_place(x, y, text_width(&text), panel, &placed) {
                placed.push((lx, ly - 9.0, lx + text_width(&text), ly + 2.0));
                let _ = writeln!(o, r##"<text x="{}" y="{}">{}</text>"##, num(lx), num(ly), escape(&text));
            }
        }
        let _ = writeln!(o, "</g>");
    }
    for (i, line) in legend.iter().enumerate() {
        let y = TOP + PANEL + 18.0 + 14.0 * i as f64;
        let _ = writeln!(o, r##"<text x="10" y="{}" fill="#333333">{}</text>"##, num(y), escape(line));
    }
    let _ = writeln!(o, "</svg>");
    o
}

/// Up to this many bodies, the dots are labelled by name; beyond it, by number with a list under the views.
const LABELLED_BODIES: usize = 10;

/// The width of a label in the figure's 11-point sans-serif font, estimated from its length.
fn text_width(text: &str) -> f64 {
    6.2 * text.chars().count() as f64 + 2.0
}

/// Where a label of width `w` for the dot at (`x`, `y`) can go: the first place, going outwards from the dot,
/// that stays inside `panel` (left, top, right, bottom) and overlaps none of the `placed` boxes; `None` if there
/// is none near the dot (the label is left out of this view; the other views and the list still name it).
fn label_place(
    x: f64,
    y: f64,
    w: f64,
    panel: (f64, f64, f64, f64),
    placed: &[(f64, f64, f64, f64)],
) -> Option<(f64, f64)> {
    let free = |lx: f64, ly: f64| {
        let (l, t, r, b) = (lx, ly - 9.0, lx + w, ly + 2.0);
        l >= panel.0
            && r <= panel.2
            && t >= panel.1
            && b <= panel.3
            && placed.iter().all(|&(pl, pt, pr, pb)| r < pl || l > pr || b < pt || t > pb)
    };
    (0..6)
        .flat_map(|step| {
            let dy = 12.0 * step as f64;
            [
                (x + 7.0, y - 6.0 - dy),
                (x + 7.0, y + 13.0 + dy),
                (x - 7.0 - w, y - 6.0 - dy),
                (x - 7.0 - w, y + 13.0 + dy),
            ]
        })
        .find(|&(lx, ly)| free(lx, ly))
}

/// The list of numbered bodies, `1 name, 2 name, ...`, broken into lines that fit `width`.
fn legend_lines(centres: &[(V3, String)], width: f64) -> Vec<String> {
    let mut lines = vec![String::from("bodies:")];
    for (k, (_, name)) in centres.iter().enumerate() {
        let item = format!(" {} {name}{}", k + 1, if k + 1 < centres.len() { "," } else { "" });
        let line = lines.last_mut().expect("the list has a first line");
        if text_width(line) + text_width(&item) > width {
            lines.push(item.trim_start().to_string());
        } else {
            line.push_str(&item);
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    const PENDULUM: &str = r#"
[model]
name = "rod"
[[coordinates]]
name = "q1"
[[parameters]]
name = "m"
unit = "kg"
[[parameters]]
name = "l"
unit = "m"
[[parameter_sets]]
name = "bench"
values = { m = 1.0, l = 0.25 }
[[bodies]]
name = "rod"
motion = "planar"
mass = "m"
inertia = "m*l^2"
angle = "q1"
position = ["l*cos(q1)", "l*sin(q1)"]
[[forces]]
name = "push"
on = "rod"
force = ["1", "0"]
point = ["l", "0"]
"#;

    const TREE: &str = r#"
[model]
name = "arm"
[[coordinates]]
name = "q1"
[[coordinates]]
name = "q2"
[[parameters]]
name = "m"
unit = "kg"
[[parameter_sets]]
name = "bench"
values = { m = 1.0 }
[[bodies]]
name = "upper"
motion = "spatial"
mass = "m"
inertia = ["m", "m", "m"]
parent = "ground"
joint = "Rz(q1)"
joint_position = ["0", "0", "1"]
centre_of_mass = ["0.5", "0", "0"]
[[bodies]]
name = "lower"
motion = "spatial"
mass = "m"
inertia = ["m", "m", "m"]
parent = "upper"
joint = "Rx(q2)"
joint_position = ["0.5", "0", "0"]
centre_of_mass = ["0", "-0.25", "0"]
"#;

    fn close(a: V3, b: V3) -> bool {
        norm(sub(a, b)) < 1e-9
    }

    #[test]
    fn a_world_form_body_gets_the_pivot_it_shares_with_the_ground() {
        let model = crate::parse_model("rod.toml", PENDULUM).expect("valid");
        let (params, set) = parameters(&model);
        assert_eq!(set, Some("bench"));
        let s = scene(&model, None, &params);
        assert_eq!(s.centres.len(), 1);
        assert!(close(s.centres[0].0, [0.25, 0.0, 0.0]));
        // The rod turns about the origin: one joint there, joined to the centre of mass.
        assert_eq!(s.joints.len(), 1);
        assert!(close(s.joints[0].0, [0.0; 3]), "{:?}", s.joints);
        assert!(s.segments.iter().any(|(a, b)| close(*a, [0.25, 0.0, 0.0]) && close(*b, [0.0; 3])));
        // The force acts a length l beyond the centre of mass along the rod.
        assert_eq!(s.forces.len(), 1);
        assert!(close(s.forces[0], [0.5, 0.0, 0.0]));
    }

    #[test]
    fn tree_form_joints_are_placed_from_the_parents() {
        let model = crate::parse_model("arm.toml", TREE).expect("valid");
        let (params, _) = parameters(&model);
        let s = scene(&model, None, &params);
        let joints: Vec<(V3, Option<V3>)> = s.joints.clone();
        assert!(close(joints[0].0, [0.0, 0.0, 1.0]) && joints[0].1 == Some([0.0, 0.0, 1.0]), "{joints:?}");
        // The elbow is half a unit along the upper arm's x axis from its centre of mass, turning about x.
        assert!(close(joints[1].0, [1.0, 0.0, 1.0]) && joints[1].1 == Some([1.0, 0.0, 0.0]), "{joints:?}");
        assert!(close(s.centres[0].0, [0.5, 0.0, 1.0]) && close(s.centres[1].0, [1.0, -0.25, 1.0]));
        assert_eq!(joints.len(), 2, "no extra joints are searched for in a tree: {joints:?}");
    }

    #[test]
    fn the_file_is_svg_with_every_view_and_body() {
        let model = crate::parse_model("arm.toml", TREE).expect("valid");
        let svg = figure(&model, None);
        assert!(svg.starts_with("<!-- @generated") && svg.trim_end().ends_with("</svg>"));
        for text in ["front view (x–z)", "side view (y–z)", "top view (x–y)", ">upper<", ">lower<", "set `bench`"]
        {
            assert!(svg.contains(text), "{text} is missing:\n{svg}");
        }
        assert!(!svg.contains("NaN") && !svg.contains("inf") && !svg.contains("-0.00"));
        assert_eq!(svg, figure(&model, None));
    }

    /// A chain of `n` links in tree form, each turning about z, one unit long along x.
    fn chain(n: usize) -> String {
        let mut t = String::from("[model]\nname = \"long\"\n[[parameters]]\nname = \"m\"\nunit = \"kg\"\n");
        t.push_str("[[parameter_sets]]\nname = \"bench\"\nvalues = { m = 1.0 }\n");
        for k in 0..n {
            t.push_str(&format!("[[coordinates]]\nname = \"q{k}\"\n"));
        }
        for k in 0..n {
            let parent = if k == 0 { "ground".to_string() } else { format!("link{}", k - 1) };
            let origin = if k == 0 { "0" } else { "1" };
            t.push_str(&format!(
                "[[bodies]]\nname = \"link{k}\"\nmotion = \"spatial\"\nmass = \"m\"\ninertia = [\"m\", \"m\", \"m\"]\n\
                 parent = \"{parent}\"\njoint = \"revolute\"\ncoordinate = \"q{k}\"\naxis = [\"0\", \"0\", \"1\"]\n\
                 origin = [\"{origin}\", \"0\", \"0\"]\ncentre_of_mass = [\"0.5\", \"0\", \"0\"]\n"
            ));
        }
        t
    }

    /// The (x, y) of every `<text>` element after the title lines.
    fn label_positions(svg: &str) -> Vec<(f64, f64, String)> {
        svg.lines()
            .filter_map(|l| {
                let rest = l.strip_prefix("<text x=\"")?;
                let (x, rest) = rest.split_once("\" y=\"")?;
                let (y, rest) = rest.split_once('"')?;
                let text = rest.split_once('>')?.1.strip_suffix("</text>")?;
                Some((x.parse().ok()?, y.parse().ok()?, text.to_string()))
            })
            .collect()
    }

    #[test]
    fn many_bodies_are_numbered_and_listed_and_labels_stay_in_their_panels() {
        let model = crate::parse_model("long.toml", &chain(14)).expect("valid");
        let svg = figure(&model, None);
        let legend: String = label_positions(&svg)
            .into_iter()
            .filter(|(x, _, _)| *x == 10.0)
            .map(|(_, _, t)| t)
            .collect::<Vec<_>>()
            .join(" ");
        for k in 0..14 {
            assert!(legend.contains(&format!("{} link{k}", k + 1)), "link{k} is not listed: {legend}");
        }
        // Every dot label is a number, lies inside the panels' band, and no two in one panel overlap.
        let labels: Vec<(f64, f64, String)> = label_positions(&svg)
            .into_iter()
            .filter(|(x, y, _)| *x != 10.0 && *y > 64.0 && *y < 64.0 + 260.0)
            .collect();
        assert!(labels.iter().filter(|(_, _, t)| t.parse::<usize>().is_ok()).count() >= 14, "{labels:?}");
        for (i, a) in labels.iter().enumerate() {
            for b in &labels[i + 1..] {
                let apart = (a.0 - b.0).abs() >= text_width(&a.2).min(text_width(&b.2)) || (a.1 - b.1).abs() >= 11.0;
                assert!(apart, "labels {a:?} and {b:?} overlap");
            }
        }
    }

    #[test]
    fn numbers_have_two_decimals_and_no_negative_zero() {
        assert_eq!(num(-0.001), "0.00");
        assert_eq!(num(1.005), "1.00");
        assert_eq!(num(-2.5), "-2.50");
    }
}
