//! The URDF front end: `#[lagrangian(urdf = "robots/ur5.urdf")]` reads a
//! robot description at compile time and turns it into the declaration a
//! user would write by hand — coordinates named after the movable joints (in
//! the file's order), one torque (or force) input per coordinate, a `let`
//! for each body's rotation and position, `kinetic` as a sum of
//! `rigid_body(..)` energies, `potential` from gravity `g` along −z, and the
//! joints' `damping` as a Rayleigh dissipation — so everything after parsing
//! (lowering, derivation, simplification, CSE, the written-out solve,
//! printing) serves URDF robots and hand declarations alike.
//!
//! ```text
//! urdf = "path",        // relative to the crate's manifest directory
//! lock(j1, j2),         // movable joints held at 0 (a gripper's fingers)
//! floating_base,        // the root link free: base_x, y, z, yaw, pitch, roll first
//! ```
//!
//! What is read: links with their `inertial` (mass, `origin xyz rpy`, the
//! inertia tensor with its products); joints `revolute`, `continuous`,
//! `prismatic` and `fixed` with `origin xyz rpy`, `axis` (normalized; default
//! x), `limit` (lower/upper are checked to be numbers with lower ≤ upper),
//! `dynamics damping`, and `mimic` (q = multiplier·q_ref + offset, no
//! coordinate of its own). Rigidly attached links (fixed joints, locked
//! joints) are merged into one body: mass, centre of mass and inertia
//! combined numerically. The base is fixed (the root link does not move), or
//! free with `floating_base`: six massless virtual bodies, slides along the
//! world's x, y, z then Z-Y-X rotations, carry the root link.
//! `floating` and `planar` joints, kinematic loops, a link without an
//! inertial that moves, and anything malformed are compile errors naming the
//! file, the element and its line.

use std::collections::HashMap;
use std::path::PathBuf;

use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use quote::{format_ident, quote_spanned};

use crate::parse::Attr;

pub mod rnea;

/// A 3-vector of numbers.
type V3 = [f64; 3];
/// A 3×3 matrix of numbers, row-major.
type M3 = [[f64; 3]; 3];

const I3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn mul_v(a: &M3, v: &V3) -> V3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn transpose(a: &M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

fn add_v(a: &V3, b: &V3) -> V3 {
    [0, 1, 2].map(|i| a[i] + b[i])
}

/// The rotation of URDF's `rpy`: Rz(yaw) Ry(pitch) Rx(roll), fixed axes.
fn rpy(r: &V3) -> M3 {
    let (sr, cr) = r[0].sin_cos();
    let (sp, cp) = r[1].sin_cos();
    let (sy, cy) = r[2].sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    mul(&rz, &mul(&ry, &rx))
}

/// A number within a few ulps of 0 or ±1 (cos(π/2) = 6.1e-17, sin(π/2) =
/// 1 − 0) becomes exact, so the structure of the frames survives into the
/// equations: the change is at most 4.4e-16, below what the file's digits
/// say about the robot.
fn snap(x: f64) -> f64 {
    const EPS: f64 = 4.0 * f64::EPSILON;
    if x.abs() < EPS {
        0.0
    } else if (x - 1.0).abs() < EPS {
        1.0
    } else if (x + 1.0).abs() < EPS {
        -1.0
    } else {
        x
    }
}

/// A rigid transform: x_parent = r x_child + p.
#[derive(Clone, Copy, Debug)]
struct Pose {
    r: M3,
    p: V3,
}

impl Pose {
    const IDENTITY: Pose = Pose { r: I3, p: [0.0; 3] };

    fn then(&self, b: &Pose) -> Pose {
        Pose {
            r: mul(&self.r, &b.r),
            p: add_v(&self.p, &mul_v(&self.r, &b.p)),
        }
    }
}

/// Mass, centre of mass and inertia about it, in one frame.
#[derive(Clone, Copy, Debug)]
struct Inertial {
    mass: f64,
    com: V3,
    inertia: M3,
}

impl Inertial {
    /// This inertial expressed in a frame where its own frame has `pose`.
    fn moved(&self, pose: &Pose) -> Inertial {
        let rt = transpose(&pose.r);
        Inertial {
            mass: self.mass,
            com: add_v(&pose.p, &mul_v(&pose.r, &self.com)),
            inertia: mul(&pose.r, &mul(&self.inertia, &rt)),
        }
    }

    /// Two rigidly joined bodies as one (parallel-axis theorem).
    fn merged(&self, b: &Inertial) -> Inertial {
        let mass = self.mass + b.mass;
        if mass == 0.0 {
            return *self;
        }
        let com = [0, 1, 2].map(|i| (self.mass * self.com[i] + b.mass * b.com[i]) / mass);
        let shift = |x: &Inertial| -> M3 {
            let d = [0, 1, 2].map(|i| x.com[i] - com[i]);
            let dd: f64 = d.iter().map(|v| v * v).sum();
            [0, 1, 2].map(|i| {
                [0, 1, 2].map(|j| {
                    x.inertia[i][j] + x.mass * (if i == j { dd } else { 0.0 } - d[i] * d[j])
                })
            })
        };
        let (sa, sb) = (shift(self), shift(b));
        Inertial {
            mass,
            com,
            inertia: [0, 1, 2].map(|i| [0, 1, 2].map(|j| sa[i][j] + sb[i][j])),
        }
    }
}

const NO_MASS: Inertial = Inertial {
    mass: 0.0,
    com: [0.0; 3],
    inertia: [[0.0; 3]; 3],
};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Revolute,
    Prismatic,
    Fixed,
}

#[derive(Debug)]
struct Joint {
    name: String,
    line: u32,
    kind: Kind,
    parent: String,
    child: String,
    origin: Pose,
    axis: V3,
    damping: f64,
    /// `[lower, upper, effort, velocity]` of `<limit>`.
    limits: [f64; 4],
    /// (joint, multiplier, offset)
    mimic: Option<(String, f64, f64, u32)>,
}

#[derive(Debug)]
struct Link {
    name: String,
    line: u32,
    inertial: Option<Inertial>,
}

/// A robot read from a URDF file.
#[derive(Debug)]
struct Robot {
    links: Vec<Link>,
    joints: Vec<Joint>,
}

/// An error in the file, at a line.
struct FileError {
    line: u32,
    message: String,
}

fn at(line: u32, message: impl Into<String>) -> FileError {
    FileError {
        line,
        message: message.into(),
    }
}

fn line_of(doc: &roxmltree::Document, node: roxmltree::Node) -> u32 {
    doc.text_pos_at(node.range().start).row
}

fn numbers<const K: usize>(
    doc: &roxmltree::Document,
    node: roxmltree::Node,
    attr: &str,
    default: [f64; K],
) -> Result<[f64; K], FileError> {
    let Some(text) = node.attribute(attr) else {
        return Ok(default);
    };
    let line = line_of(doc, node);
    let parts: Vec<&str> = text.split_whitespace().collect();
    if parts.len() != K {
        return Err(at(
            line,
            format!(
                "`<{} {attr}=\"{text}\">` needs {K} numbers, found {}",
                node.tag_name().name(),
                parts.len()
            ),
        ));
    }
    let mut out = [0.0; K];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                at(
                    line,
                    format!(
                        "`<{} {attr}=\"{text}\">`: `{p}` is not a finite number",
                        node.tag_name().name()
                    ),
                )
            })?;
    }
    Ok(out)
}

fn number(
    doc: &roxmltree::Document,
    node: roxmltree::Node,
    attr: &str,
    default: Option<f64>,
) -> Result<f64, FileError> {
    match (node.attribute(attr), default) {
        (None, Some(d)) => Ok(d),
        (None, None) => Err(at(
            line_of(doc, node),
            format!("`<{}>` needs a `{attr}` attribute", node.tag_name().name()),
        )),
        (Some(_), _) => Ok(numbers::<1>(doc, node, attr, [0.0])?[0]),
    }
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(tag))
}

fn name_of(doc: &roxmltree::Document, node: roxmltree::Node) -> Result<String, FileError> {
    node.attribute("name").map(str::to_owned).ok_or_else(|| {
        at(
            line_of(doc, node),
            format!("`<{}>` has no `name`", node.tag_name().name()),
        )
    })
}

fn pose(doc: &roxmltree::Document, node: roxmltree::Node) -> Result<Pose, FileError> {
    match child(node, "origin") {
        None => Ok(Pose::IDENTITY),
        Some(o) => {
            let xyz = numbers(doc, o, "xyz", [0.0; 3])?;
            let r = numbers(doc, o, "rpy", [0.0; 3])?;
            Ok(Pose {
                r: rpy(&r).map(|row| row.map(snap)),
                p: xyz,
            })
        }
    }
}

fn read_robot(text: &str) -> Result<Robot, FileError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        at(pos.row, format!("not well-formed XML: {e}"))
    })?;
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(at(
            line_of(&doc, root),
            format!(
                "the root element is `<{}>`, not `<robot>`",
                root.tag_name().name()
            ),
        ));
    }
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for node in root.children().filter(|n| n.is_element()) {
        let line = line_of(&doc, node);
        if node.has_tag_name("link") {
            let name = name_of(&doc, node)?;
            let inertial = match child(node, "inertial") {
                None => None,
                Some(i) => {
                    let mass_node = child(i, "mass").ok_or_else(|| {
                        at(
                            line_of(&doc, i),
                            format!("link `{name}`: `<inertial>` has no `<mass>`"),
                        )
                    })?;
                    let mass = number(&doc, mass_node, "value", None)?;
                    if mass < 0.0 {
                        return Err(at(
                            line_of(&doc, mass_node),
                            format!("link `{name}`: negative mass {mass}"),
                        ));
                    }
                    let frame = pose(&doc, i)?;
                    let t = child(i, "inertia").ok_or_else(|| {
                        at(
                            line_of(&doc, i),
                            format!("link `{name}`: `<inertial>` has no `<inertia>`"),
                        )
                    })?;
                    let mut v = [0.0; 6];
                    for (k, key) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                        .iter()
                        .enumerate()
                    {
                        v[k] = number(&doc, t, key, None)?;
                    }
                    let [ixx, ixy, ixz, iyy, iyz, izz] = v;
                    let local = Inertial {
                        mass,
                        com: [0.0; 3],
                        inertia: [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]],
                    };
                    Some(local.moved(&frame))
                }
            };
            links.push(Link {
                name,
                line,
                inertial,
            });
        } else if node.has_tag_name("joint") {
            let name = name_of(&doc, node)?;
            let kind = match node.attribute("type") {
                Some("revolute" | "continuous") => Kind::Revolute,
                Some("prismatic") => Kind::Prismatic,
                Some("fixed") => Kind::Fixed,
                Some(other @ ("floating" | "planar")) => {
                    return Err(at(
                        line,
                        format!(
                            "joint `{name}`: type `{other}` is not supported (the base is fixed; \
                             declare a free body by hand with `rigid_body`)"
                        ),
                    ));
                }
                Some(other) => {
                    return Err(at(line, format!("joint `{name}`: unknown type `{other}`")));
                }
                None => return Err(at(line, format!("joint `{name}` has no `type`"))),
            };
            let link_of = |tag: &str| -> Result<String, FileError> {
                child(node, tag)
                    .and_then(|c| c.attribute("link"))
                    .map(str::to_owned)
                    .ok_or_else(|| at(line, format!("joint `{name}` has no `<{tag} link=\"..\">`")))
            };
            let (parent, child_link) = (link_of("parent")?, link_of("child")?);
            let origin = pose(&doc, node)?;
            let mut axis = match child(node, "axis") {
                Some(a) => numbers(&doc, a, "xyz", [1.0, 0.0, 0.0])?,
                None => [1.0, 0.0, 0.0],
            };
            if kind != Kind::Fixed {
                let n = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
                if n == 0.0 {
                    return Err(at(line, format!("joint `{name}`: the axis is zero")));
                }
                axis = axis.map(|x| snap(x / n));
            }
            // [lower, upper, effort, velocity]; unbounded where the file
            // gives none, and a continuous joint's position always is.
            let mut limits = [
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::INFINITY,
                f64::INFINITY,
            ];
            if let Some(l) = child(node, "limit") {
                let lower = number(&doc, l, "lower", Some(0.0))?;
                let upper = number(&doc, l, "upper", Some(0.0))?;
                if lower > upper {
                    return Err(at(
                        line_of(&doc, l),
                        format!("joint `{name}`: limit lower {lower} > upper {upper}"),
                    ));
                }
                let effort = number(&doc, l, "effort", Some(f64::INFINITY))?;
                let velocity = number(&doc, l, "velocity", Some(f64::INFINITY))?;
                if effort < 0.0 || velocity < 0.0 {
                    return Err(at(
                        line_of(&doc, l),
                        format!("joint `{name}`: a negative effort or velocity limit"),
                    ));
                }
                limits = [lower, upper, effort, velocity];
                if node.attribute("type") == Some("continuous") {
                    limits[0] = f64::NEG_INFINITY;
                    limits[1] = f64::INFINITY;
                }
            }
            let damping = match child(node, "dynamics") {
                Some(d) => number(&doc, d, "damping", Some(0.0))?,
                None => 0.0,
            };
            if damping < 0.0 {
                return Err(at(
                    line,
                    format!("joint `{name}`: negative damping {damping}"),
                ));
            }
            let mimic = match child(node, "mimic") {
                None => None,
                Some(m) => {
                    let of = m.attribute("joint").ok_or_else(|| {
                        at(
                            line_of(&doc, m),
                            format!("joint `{name}`: `<mimic>` has no `joint`"),
                        )
                    })?;
                    Some((
                        of.to_owned(),
                        number(&doc, m, "multiplier", Some(1.0))?,
                        number(&doc, m, "offset", Some(0.0))?,
                        line_of(&doc, m),
                    ))
                }
            };
            joints.push(Joint {
                name,
                line,
                kind,
                parent,
                child: child_link,
                origin,
                axis,
                damping,
                limits,
                mimic,
            });
        }
    }
    Ok(Robot { links, joints })
}

/// An identifier from a URDF name, in Rust's snake case so the generated
/// locals raise no lint: ASCII letters lowercased, characters other than
/// letters, digits and `_` become `_`, a leading digit gets `j_`, a keyword
/// `_` (`FL_HAA` → `fl_haa`).
fn ident_text(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "j_");
    }
    if syn::parse_str::<Ident>(&s).is_err() {
        s.push('_');
    }
    s
}

/// A number token, negative numbers in parentheses.
fn num(x: f64, span: Span) -> TokenStream {
    let mut lit = Literal::f64_unsuffixed(x.abs());
    lit.set_span(span);
    if x.is_sign_negative() && x != 0.0 {
        let mut minus = Punct::new('-', Spacing::Alone);
        minus.set_span(span);
        let inner: TokenStream = [TokenTree::Punct(minus), TokenTree::Literal(lit)]
            .into_iter()
            .collect();
        let mut g = Group::new(Delimiter::Parenthesis, inner);
        g.set_span(span);
        TokenTree::Group(g).into()
    } else {
        TokenTree::Literal(lit).into()
    }
}

fn vec_tokens(v: &V3, span: Span) -> TokenStream {
    let [a, b, c] = v.map(|x| num(x, span));
    quote_spanned!(span=> [#a, #b, #c])
}

fn mat_tokens(m: &M3, span: Span) -> TokenStream {
    let [a, b, c] = m.map(|r| vec_tokens(&r, span));
    quote_spanned!(span=> [#a, #b, #c])
}

/// The URDF's declaration, as tokens of the attribute language, and its
/// tree of bodies for the recursive Newton–Euler forcing ([`rnea`]).
struct Declaration {
    tokens: TokenStream,
    tree: Tree,
}

/// The bodies of a robot, base outwards (a parent before its children), as
/// numbers: what [`rnea`] builds the forcing from.
#[derive(Debug, Clone)]
pub struct Tree {
    bodies: Vec<TreeBody>,
    /// Joint damping per coordinate.
    damping: Vec<f64>,
    /// `[lower, upper, effort, velocity]` per coordinate, from `<limit>`.
    pub limits: Vec<[f64; 4]>,
}

#[derive(Debug, Clone)]
struct TreeBody {
    parent: Option<usize>,
    /// The joint frame in the parent body's frame.
    origin: Pose,
    kind: Kind,
    axis: V3,
    /// q_joint = multiplier · q[coord] + offset.
    coord: usize,
    multiplier: f64,
    offset: f64,
    inertial: Inertial,
}

/// How a body moves relative to its parent body.
struct Body {
    /// Identifier stem (the child link of its joint).
    stem: String,
    /// The parent body, `None` for the fixed base.
    parent: Option<usize>,
    /// The joint frame in the parent body's frame.
    origin: Pose,
    kind: Kind,
    axis: V3,
    /// The joint variable: a coordinate, or `multiplier·coordinate + offset`.
    motion: TokenStream,
    /// That coordinate's index, the multiplier and the offset.
    coord: usize,
    multiplier: f64,
    offset: f64,
    inertial: Inertial,
    /// Whether any of its links has an `<inertial>`.
    has_inertial: bool,
    /// The line of its first link and the joint that moves it.
    link_line: u32,
    link: String,
    joint: String,
}

/// The six joints of a floating base, base outwards: slides along x, y, z of
/// the world, then Z-Y-X (yaw, pitch, roll) rotations; the root link hangs
/// from the last. Pitch ±π/2 is the parametrization's singularity.
const FLOATING: [(&str, Kind, V3); 6] = [
    ("base_x", Kind::Prismatic, [1.0, 0.0, 0.0]),
    ("base_y", Kind::Prismatic, [0.0, 1.0, 0.0]),
    ("base_z", Kind::Prismatic, [0.0, 0.0, 1.0]),
    ("base_yaw", Kind::Revolute, [0.0, 0.0, 1.0]),
    ("base_pitch", Kind::Revolute, [0.0, 1.0, 0.0]),
    ("base_roll", Kind::Revolute, [1.0, 0.0, 0.0]),
];

fn build(
    robot: &Robot,
    locked: &[(String, Span)],
    floating: bool,
    span: Span,
) -> Result<Declaration, FileError> {
    let link_index: HashMap<&str, usize> = {
        let mut m = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if m.insert(l.name.as_str(), i).is_some() {
                return Err(at(l.line, format!("link `{}` is declared twice", l.name)));
            }
        }
        m
    };
    let mut joint_index: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        if joint_index.insert(joint.name.as_str(), j).is_some() {
            return Err(at(
                joint.line,
                format!("joint `{}` is declared twice", joint.name),
            ));
        }
        for l in [&joint.parent, &joint.child] {
            if !link_index.contains_key(l.as_str()) {
                return Err(at(
                    joint.line,
                    format!(
                        "joint `{}` names link `{l}`, which is not declared",
                        joint.name
                    ),
                ));
            }
        }
        let c = link_index[joint.child.as_str()];
        if let Some(other) = parent_joint[c] {
            return Err(at(
                joint.line,
                format!(
                    "link `{}` is the child of joints `{}` and `{}`: a kinematic loop, which a \
                     URDF tree cannot describe (declare the chain by hand with `constraints`)",
                    joint.child, robot.joints[other].name, joint.name
                ),
            ));
        }
        parent_joint[c] = Some(j);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(at(
                robot.joints.first().map_or(1, |j| j.line),
                "every link is the child of a joint: the joints form a loop, with no root link",
            ));
        }
        [a, b, ..] => {
            return Err(at(
                robot.links[*b].line,
                format!(
                    "the file has more than one root link (`{}` and `{}` are children of no \
                     joint): a robot is one tree",
                    robot.links[*a].name, robot.links[*b].name
                ),
            ));
        }
    };
    // A loop not through the root: some link never reached from it.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        children[link_index[joint.parent.as_str()]].push(j);
    }
    let is_locked = |j: &Joint| locked.iter().any(|(n, _)| *n == j.name);
    // Coordinates: movable, not locked, not mimic, in file order.
    let mut coordinate_of: HashMap<&str, Ident> = HashMap::new();
    let mut coords: Vec<(Ident, &Joint)> = Vec::new();
    let virtual_joints: Vec<Joint> = FLOATING
        .iter()
        .filter(|_| floating)
        .map(|(name, kind, axis)| Joint {
            name: (*name).to_owned(),
            line: robot.links[root].line,
            kind: *kind,
            parent: String::new(),
            child: String::new(),
            origin: Pose::IDENTITY,
            axis: *axis,
            damping: 0.0,
            limits: [
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::INFINITY,
                f64::INFINITY,
            ],
            mimic: None,
        })
        .collect();
    for joint in virtual_joints.iter().chain(&robot.joints) {
        if joint.kind != Kind::Fixed && joint.mimic.is_none() && !is_locked(joint) {
            let id = Ident::new(&ident_text(&joint.name), span);
            if let Some((_, other)) = coords.iter().find(|(c, _)| *c == id) {
                return Err(at(
                    joint.line,
                    format!(
                        "joints `{}` and `{}` both become the coordinate `{id}`",
                        other.name, joint.name
                    ),
                ));
            }
            coordinate_of.insert(joint.name.as_str(), id.clone());
            coords.push((id, joint));
        }
    }
    // Walk the tree from the root: each movable joint starts a body; fixed
    // and locked joints (and mimics of locked joints) merge into the body
    // they hang from.
    let mut bodies: Vec<Body> = Vec::new();
    let mut seen = vec![false; robot.links.len()];
    // (link, body it belongs to, its pose in that body's frame)
    // A floating base: six massless bodies from the world to the root link.
    for (k, joint) in virtual_joints.iter().enumerate() {
        let q = &coordinate_of[joint.name.as_str()];
        bodies.push(Body {
            stem: joint.name.clone(),
            parent: k.checked_sub(1),
            origin: Pose::IDENTITY,
            kind: joint.kind,
            axis: joint.axis,
            motion: quote_spanned!(span=> #q),
            coord: k,
            multiplier: 1.0,
            offset: 0.0,
            inertial: NO_MASS,
            has_inertial: true,
            link_line: joint.line,
            link: robot.links[root].name.clone(),
            joint: joint.name.clone(),
        });
    }
    let root_body = bodies.len().checked_sub(1);
    if let Some(b) = root_body {
        // The root link is the last virtual body's: its stem names it.
        bodies[b].stem = format!("{}_{}", FLOATING[5].0, ident_text(&robot.links[root].name));
        bodies[b].has_inertial = false;
    }
    let mut stack: Vec<(usize, Option<usize>, Pose)> = vec![(root, root_body, Pose::IDENTITY)];
    let mut base_inertial = NO_MASS;
    while let Some((link, body, pose)) = stack.pop() {
        seen[link] = true;
        if let Some(inertial) = &robot.links[link].inertial {
            let moved = inertial.moved(&pose);
            match body {
                Some(b) => {
                    bodies[b].inertial = bodies[b].inertial.merged(&moved);
                    bodies[b].has_inertial = true;
                }
                None => base_inertial = base_inertial.merged(&moved),
            }
        }
        // Children in reverse file order on the stack, so bodies come out in
        // file order.
        for &j in children[link].iter().rev() {
            let joint = &robot.joints[j];
            let c = link_index[joint.child.as_str()];
            let frame = pose.then(&joint.origin);
            let motion = if joint.kind == Kind::Fixed || is_locked(joint) {
                None
            } else if let Some((of, k, offset, mline)) = &joint.mimic {
                let Some(&r) = joint_index.get(of.as_str()) else {
                    return Err(at(
                        *mline,
                        format!(
                            "joint `{}` mimics `{of}`, which is not declared",
                            joint.name
                        ),
                    ));
                };
                let reference = &robot.joints[r];
                if reference.mimic.is_some() {
                    return Err(at(
                        *mline,
                        format!(
                            "joint `{}` mimics `{of}`, itself a mimic joint: mimic the joint \
                             it follows directly",
                            joint.name
                        ),
                    ));
                }
                match coordinate_of.get(of.as_str()) {
                    // Mimic of a locked or fixed joint: held at its offset.
                    None => {
                        if *offset != 0.0 {
                            return Err(at(
                                *mline,
                                format!(
                                    "joint `{}` mimics the locked joint `{of}` with offset \
                                     {offset}: lock `{}` too, or unlock `{of}`",
                                    joint.name, joint.name
                                ),
                            ));
                        }
                        None
                    }
                    Some(q) => {
                        let index = coords
                            .iter()
                            .position(|(c, _)| c == q)
                            .expect("a coordinate");
                        let (kt, o) = (num(*k, span), num(*offset, span));
                        Some((quote_spanned!(span=> (#kt * #q + #o)), index, *k, *offset))
                    }
                }
            } else {
                let q = &coordinate_of[joint.name.as_str()];
                let index = coords
                    .iter()
                    .position(|(c, _)| c == q)
                    .expect("a coordinate");
                Some((quote_spanned!(span=> #q), index, 1.0, 0.0))
            };
            match motion {
                None => stack.push((c, body, frame)),
                Some((motion, coord, multiplier, offset)) => {
                    let b = bodies.len();
                    bodies.push(Body {
                        stem: ident_text(&robot.links[c].name),
                        parent: body,
                        origin: frame,
                        kind: joint.kind,
                        axis: joint.axis,
                        motion,
                        coord,
                        multiplier,
                        offset,
                        inertial: NO_MASS,
                        has_inertial: false,
                        link_line: robot.links[c].line,
                        link: robot.links[c].name.clone(),
                        joint: joint.name.clone(),
                    });
                    stack.push((c, Some(b), Pose::IDENTITY));
                }
            }
        }
    }
    let _ = base_inertial;
    if let Some(l) = (0..robot.links.len()).find(|&l| !seen[l]) {
        return Err(at(
            robot.links[l].line,
            format!(
                "link `{}` is not connected to the root link `{}` (its joints form a loop)",
                robot.links[l].name, robot.links[root].name
            ),
        ));
    }
    if coords.is_empty() {
        return Err(at(1, "the robot has no movable joint"));
    }
    if let Some(b) = bodies.iter().find(|b| !b.has_inertial) {
        return Err(at(
            b.link_line,
            format!(
                "link `{}` moves with joint `{}` but neither it nor a link fixed to it has an \
                 `<inertial>`: give it one (a massless link is `<mass value=\"0\"/>` with a \
                 zero `<inertia>`), or make the joint `fixed`",
                b.link, b.joint
            ),
        ));
    }
    // Tokens.
    let mut lets = TokenStream::new();
    let mut kinetic: Vec<TokenStream> = Vec::new();
    let mut potential: Vec<TokenStream> = Vec::new();
    for body in &bodies {
        let r = format_ident!("r_{}", body.stem, span = span);
        let p = format_ident!("p_{}", body.stem, span = span);
        let (rp, pp) = match body.parent {
            None => (None, None),
            Some(b) => Some((
                format_ident!("r_{}", bodies[b].stem, span = span),
                format_ident!("p_{}", bodies[b].stem, span = span),
            ))
            .unzip(),
        };
        // Rotation: R_parent · R_origin · R_joint.
        let mut factors: Vec<TokenStream> = Vec::new();
        if let Some(rp) = &rp {
            factors.push(quote_spanned!(span=> #rp));
        }
        if body.origin.r != I3 {
            factors.push(mat_tokens(&body.origin.r, span));
        }
        let motion = &body.motion;
        if body.kind == Kind::Revolute {
            let axis = body.axis;
            let unit = (0..3)
                .find(|&k| axis[k].abs() == 1.0 && axis.iter().filter(|x| **x == 0.0).count() == 2);
            factors.push(match unit {
                Some(k) => {
                    let f = format_ident!("{}", ["rot_x", "rot_y", "rot_z"][k], span = span);
                    if axis[k] > 0.0 {
                        quote_spanned!(span=> #f(#motion))
                    } else {
                        quote_spanned!(span=> #f(-(#motion)))
                    }
                }
                None => {
                    let a = vec_tokens(&axis, span);
                    quote_spanned!(span=> rot_axis(#a, #motion))
                }
            });
        }
        let rot = if factors.is_empty() {
            quote_spanned!(span=> identity(3))
        } else {
            let mut it = factors.into_iter();
            let first = it.next().expect("one factor");
            it.fold(first, |acc, f| quote_spanned!(span=> #acc * #f))
        };
        // Position: p_parent + R_parent · (o + [R_origin · axis · q]).
        let o = vec_tokens(&body.origin.p, span);
        let mut offset = quote_spanned!(span=> #o);
        if body.kind == Kind::Prismatic {
            let ax = vec_tokens(&mul_v(&body.origin.r, &body.axis).map(snap), span);
            offset = quote_spanned!(span=> (#offset + #motion * #ax));
        }
        let pos = match (&rp, &pp) {
            (Some(rp), Some(pp)) => quote_spanned!(span=> #pp + #rp * #offset),
            _ => offset,
        };
        lets.extend(quote_spanned!(span=> let #r = #rot, let #p = #pos,));
        let i = &body.inertial;
        if i.mass > 0.0 {
            let c = format_ident!("c_{}", body.stem, span = span);
            let com = vec_tokens(&i.com, span);
            lets.extend(quote_spanned!(span=> let #c = #p + #r * #com,));
            let m = num(i.mass, span);
            let inertia = mat_tokens(&i.inertia, span);
            kinetic.push(quote_spanned!(span=> rigid_body(#m, #inertia, #r, #c)));
            potential.push(quote_spanned!(span=> #m * g * #c[2]));
        } else if i.inertia.iter().flatten().any(|x| *x != 0.0) {
            return Err(at(
                1,
                format!("body `{}` has inertia but no mass", body.stem),
            ));
        }
    }
    if kinetic.is_empty() {
        return Err(at(
            1,
            "no moving link has a mass: the kinetic energy is zero",
        ));
    }
    let names: Vec<&Ident> = coords.iter().map(|(c, _)| c).collect();
    let taus: Vec<Ident> = names
        .iter()
        .map(|c| format_ident!("tau_{}", c, span = span))
        .collect();
    let damping: Vec<TokenStream> = coords
        .iter()
        .filter(|(_, j)| j.damping > 0.0)
        .map(|(c, j)| {
            let d = num(0.5 * j.damping, span);
            quote_spanned!(span=> #d * dt(#c).powi(2))
        })
        .collect();
    let mut tokens = quote_spanned!(span=>
        coordinates(#(#names),*),
        inputs(#(#taus),*),
        #lets
        kinetic = #(#kinetic)+*,
        potential = #(#potential)+*,
        forces = [#(#taus),*],
    );
    if !damping.is_empty() {
        tokens.extend(quote_spanned!(span=> dissipation = #(#damping)+*,));
    }
    let tree = Tree {
        bodies: bodies
            .iter()
            .map(|b| TreeBody {
                parent: b.parent,
                origin: b.origin,
                kind: b.kind,
                axis: b.axis,
                coord: b.coord,
                multiplier: b.multiplier,
                offset: b.offset,
                inertial: b.inertial,
            })
            .collect(),
        damping: coords.iter().map(|(_, j)| j.damping).collect(),
        limits: coords.iter().map(|(_, j)| j.limits).collect(),
    };
    Ok(Declaration { tokens, tree })
}

/// `impl` items of a URDF robot: its joints' limits as constants.
pub fn limit_items(tree: &Tree) -> TokenStream {
    let value = |x: f64| -> TokenStream {
        if x == f64::INFINITY {
            quote::quote!(::core::primitive::f64::INFINITY)
        } else if x == f64::NEG_INFINITY {
            quote::quote!(::core::primitive::f64::NEG_INFINITY)
        } else {
            num(x, Span::call_site())
        }
    };
    let n = tree.limits.len();
    let pos = tree.limits.iter().map(|l| {
        let (a, b) = (value(l[0]), value(l[1]));
        quote::quote!([#a, #b])
    });
    let effort = tree.limits.iter().map(|l| value(l[2]));
    let velocity = tree.limits.iter().map(|l| value(l[3]));
    quote::quote! {
        /// Each coordinate's `[lower, upper]` position limit from the URDF's
        /// `<limit>` (rad or m; infinite for a continuous joint or none given).
        pub const JOINT_LIMITS: [[f64; 2]; #n] = [#(#pos),*];
        /// Each coordinate's `effort` limit from the URDF (N m or N; infinite
        /// where none is given).
        pub const EFFORT_LIMITS: [f64; #n] = [#(#effort),*];
        /// Each coordinate's `velocity` limit from the URDF (rad/s or m/s;
        /// infinite where none is given).
        pub const VELOCITY_LIMITS: [f64; #n] = [#(#velocity),*];
    }
}

/// The `urdf = "..."` of an attribute, with the joints it locks.
#[derive(Debug, Clone)]
pub struct UrdfDecl {
    /// The path as written.
    pub path: syn::LitStr,
    /// `lock(j1, j2)`: joints held at zero.
    pub locked: Vec<Ident>,
    /// `floating_base`: the root link moves freely (six more coordinates
    /// first, `base_x` .. `base_roll`).
    pub floating: bool,
}

/// Where the file is: relative paths from the manifest directory of the
/// crate being compiled (`CARGO_MANIFEST_DIR`), as `include_str!` would not
/// (it is relative to the source file, which a proc-macro cannot see).
fn resolve(path: &str) -> PathBuf {
    let p = PathBuf::from(path);
    if p.is_absolute() {
        return p;
    }
    match std::env::var_os("CARGO_MANIFEST_DIR") {
        Some(dir) => PathBuf::from(dir).join(p),
        None => p,
    }
}

/// Replaces `urdf = ".."` by the declaration the file describes, keeping the
/// attribute's other settings (`crate`, `jacobians`, budgets). Returns the
/// absolute path of the file read, for the generated code to depend on.
pub fn apply(attr: &mut Attr) -> syn::Result<Option<(PathBuf, Tree)>> {
    let Some(decl) = attr.urdf.take() else {
        return Ok(None);
    };
    let span = decl.path.span();
    let clash = |what: &str| {
        syn::Error::new(
            span,
            format!("a `urdf` declaration declares `{what}` itself: remove one of the two"),
        )
    };
    if attr.coordinates.is_some() {
        return Err(clash("coordinates"));
    }
    if !attr.inputs.is_empty() {
        return Err(clash("inputs"));
    }
    for (what, given) in [
        ("kinetic", attr.kinetic.is_some()),
        ("potential", attr.potential.is_some()),
        ("forces", attr.forces.is_some() || attr.power.is_some()),
        ("dissipation", attr.dissipation.is_some()),
        ("let", !attr.lets.is_empty()),
    ] {
        if given {
            return Err(clash(what));
        }
    }
    let written = decl.path.value();
    let path = resolve(&written);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        syn::Error::new(
            span,
            format!("cannot read the URDF file `{}`: {e}", path.display()),
        )
    })?;
    let file_error =
        |e: FileError| syn::Error::new(span, format!("{written}:{}: {}", e.line, e.message));
    let robot = read_robot(&text).map_err(file_error)?;
    let locked: Vec<(String, Span)> = decl
        .locked
        .iter()
        .map(|i| (i.to_string(), i.span()))
        .collect();
    for (name, s) in &locked {
        if !robot.joints.iter().any(|j| j.name == *name) {
            return Err(syn::Error::new(
                *s,
                format!("`{written}` has no joint `{name}` to lock"),
            ));
        }
    }
    let declaration = build(&robot, &locked, decl.floating, span).map_err(file_error)?;
    let parsed: Attr = syn::parse2(declaration.tokens).map_err(|e| {
        syn::Error::new(
            span,
            format!("internal error: the declaration made from `{written}` does not parse: {e}"),
        )
    })?;
    attr.coordinates = parsed.coordinates;
    attr.inputs = parsed.inputs;
    attr.lets = parsed.lets;
    attr.kinetic = parsed.kinetic;
    attr.potential = parsed.potential;
    attr.forces = parsed.forces;
    attr.dissipation = parsed.dissipation;
    Ok(Some((path, declaration.tree)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(body: &str) -> String {
        format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{body}\n</robot>\n")
    }

    fn err(text: &str) -> String {
        match read_robot(text).and_then(|r| build(&r, &[], false, Span::call_site())) {
            Ok(_) => panic!("expected an error"),
            Err(e) => format!("{}: {}", e.line, e.message),
        }
    }

    const LINK: &str = "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" \
                        iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>";

    #[test]
    fn rpy_is_fixed_axis_roll_pitch_yaw() {
        // Rz(yaw) Ry(pitch) Rx(roll) applied to x for roll = 0, pitch = 0,
        // yaw = π/2 takes x to y.
        let r = rpy(&[0.0, 0.0, std::f64::consts::FRAC_PI_2]).map(|row| row.map(snap));
        assert_eq!(mul_v(&r, &[1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        // Roll then yaw: z → −y (roll π/2) → x (yaw π/2).
        let h = std::f64::consts::FRAC_PI_2;
        let r = rpy(&[h, 0.0, h]).map(|row| row.map(snap));
        assert_eq!(mul_v(&r, &[0.0, 0.0, 1.0]), [1.0, 0.0, 0.0]);
    }

    #[test]
    fn merging_keeps_mass_centre_and_inertia_about_the_joint() {
        // Two unit point masses at x = ±1: mass 2 at 0, Izz = Iyy = 2.
        let a = Inertial {
            mass: 1.0,
            com: [1.0, 0.0, 0.0],
            inertia: [[0.0; 3]; 3],
        };
        let b = Inertial {
            com: [-1.0, 0.0, 0.0],
            ..a
        };
        let m = a.merged(&b);
        assert_eq!(m.mass, 2.0);
        assert_eq!(m.com, [0.0; 3]);
        assert_eq!(
            m.inertia,
            [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]
        );
    }

    #[test]
    fn file_errors_name_the_element_and_line() {
        let e = err(&robot(
            "<link name=\"a\"/>\n<joint name=\"j\" type=\"revolute\">",
        ));
        assert!(e.contains("not well-formed XML"), "{e}");
        let e = err(&robot(&format!(
            "<link name=\"a\"/>\n<link name=\"b\">{LINK}</link>\n\
             <joint name=\"j\" type=\"floating\"><parent link=\"a\"/><child link=\"b\"/></joint>"
        )));
        assert!(e.starts_with("5: joint `j`: type `floating`"), "{e}");
        let e = err(&robot(&format!(
            "<link name=\"a\"/>\n<link name=\"b\">{LINK}</link>\n\
             <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"c\"/></joint>"
        )));
        assert!(
            e.contains("joint `j` names link `c`, which is not declared"),
            "{e}"
        );
        let e = err(&robot(&format!(
            "<link name=\"a\"/>\n<link name=\"b\">{LINK}</link>\n<link name=\"c\">{LINK}</link>\n\
             <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
             <joint name=\"j2\" type=\"revolute\"><parent link=\"c\"/><child link=\"b\"/></joint>"
        )));
        assert!(e.starts_with("7: ") && e.contains("kinematic loop"), "{e}");
        let e = err(&robot(&format!(
            "<link name=\"a\"/>\n<link name=\"b\">{LINK}</link>\n\
             <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
             <origin xyz=\"0 nan 0\"/></joint>"
        )));
        assert!(e.contains("`nan` is not a finite number"), "{e}");
        let e = err(&robot(
            "<link name=\"a\"/>\n<link name=\"b\"><inertial><mass value=\"-1\"/></inertial></link>\n\
             <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>",
        ));
        assert!(e.starts_with("4: link `b`: negative mass"), "{e}");
    }

    #[test]
    fn a_two_link_arm_becomes_a_declaration() {
        let text = robot(&format!(
            "<link name=\"base\"/>\n<link name=\"upper\">{LINK}</link>\n<link name=\"lower\">{LINK}</link>\n\
             <joint name=\"shoulder\" type=\"continuous\"><parent link=\"base\"/><child link=\"upper\"/>\
             <axis xyz=\"0 0 1\"/></joint>\n\
             <joint name=\"elbow\" type=\"revolute\"><parent link=\"upper\"/><child link=\"lower\"/>\
             <origin xyz=\"1 0 0\" rpy=\"1.5707963267948966 0 0\"/><axis xyz=\"0 -1 0\"/>\
             <dynamics damping=\"0.5\"/></joint>"
        ));
        let r = read_robot(&text).unwrap_or_else(|e| panic!("{}", e.message));
        let d =
            build(&r, &[], false, Span::call_site()).unwrap_or_else(|e| panic!("{}", e.message));
        let s = d.tokens.to_string();
        assert!(
            s.starts_with("coordinates (shoulder , elbow) , inputs (tau_shoulder , tau_elbow)"),
            "{s}"
        );
        assert!(s.contains("let r_upper = rot_z (shoulder)"), "{s}");
        assert!(s.contains("rot_y (- (elbow))"), "{s}");
        // The exact rotation of roll π/2.
        assert!(
            s.contains("[[1.0 , 0.0 , 0.0] , [0.0 , 0.0 , (- 1.0)] , [0.0 , 1.0 , 0.0]]"),
            "{s}"
        );
        assert!(
            s.contains("dissipation = 0.25 * dt (elbow) . powi (2)"),
            "{s}"
        );
    }
}
