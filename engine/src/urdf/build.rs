//! From links and joints to the declaration: the tree walk (fixed links
//! merged, mimic and locked joints, a floating base) and the tokens of the
//! attribute language a user would write, with the [`Tree`] the
//! Newton–Euler forcing is built from.

use std::collections::HashMap;

use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use quote::{format_ident, quote_spanned};

use super::geometry::{I3, Inertial, M3, NO_MASS, Pose, V3, mul_v, rpy, snap};
use super::read::{FileError, Joint, Kind, Robot, at};

/// An identifier from a URDF name, in Rust's snake case so the generated
/// locals raise no lint: ASCII letters lowercased, characters other than
/// letters, digits and `_` become `_`, a leading digit gets `j_`, a keyword
/// `_` (`FL_HAA` → `fl_haa`).
pub(super) fn ident_text(name: &str) -> String {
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
pub(super) fn num(x: f64, span: Span) -> TokenStream {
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

pub(super) fn vec_tokens(v: &V3, span: Span) -> TokenStream {
    let [a, b, c] = v.map(|x| num(x, span));
    quote_spanned!(span=> [#a, #b, #c])
}

pub(super) fn mat_tokens(m: &M3, span: Span) -> TokenStream {
    let [a, b, c] = m.map(|r| vec_tokens(&r, span));
    quote_spanned!(span=> [#a, #b, #c])
}

/// The URDF's declaration, as tokens of the attribute language, and its
/// tree of bodies for the recursive Newton–Euler forcing ([`super::rnea`]).
pub(super) struct Declaration {
    pub(super) tokens: TokenStream,
    pub(super) tree: Tree,
}

/// The bodies of a robot, base outwards (a parent before its children), as
/// numbers: what [`super::rnea`] builds the forcing from.
#[derive(Debug, Clone)]
pub struct Tree {
    pub(super) bodies: Vec<TreeBody>,
    /// Joint damping per coordinate.
    pub(super) damping: Vec<f64>,
    /// `[lower, upper, effort, velocity]` per coordinate, from `<limit>`.
    pub limits: Vec<[f64; 4]>,
}

#[derive(Debug, Clone)]
pub(super) struct TreeBody {
    pub(super) parent: Option<usize>,
    /// The joint frame in the parent body's frame.
    pub(super) origin: Pose,
    pub(super) kind: Kind,
    pub(super) axis: V3,
    /// q_joint = multiplier · q[coord] + offset.
    pub(super) coord: usize,
    pub(super) multiplier: f64,
    pub(super) offset: f64,
    pub(super) inertial: Inertial,
}

/// How a body moves relative to its parent body.
pub(super) struct Body {
    /// Identifier stem (the child link of its joint).
    pub(super) stem: String,
    /// The parent body, `None` for the fixed base.
    pub(super) parent: Option<usize>,
    /// The joint frame in the parent body's frame.
    pub(super) origin: Pose,
    pub(super) kind: Kind,
    pub(super) axis: V3,
    /// The joint variable: a coordinate, or `multiplier·coordinate + offset`.
    pub(super) motion: TokenStream,
    /// That coordinate's index, the multiplier and the offset.
    pub(super) coord: usize,
    pub(super) multiplier: f64,
    pub(super) offset: f64,
    pub(super) inertial: Inertial,
    /// Whether any of its links has an `<inertial>`.
    pub(super) has_inertial: bool,
    /// The line of its first link and the joint that moves it.
    pub(super) link_line: u32,
    pub(super) link: String,
    pub(super) joint: String,
}

/// The six joints of a floating base, base outwards: slides along x, y, z of
/// the world, then Z-Y-X (yaw, pitch, roll) rotations; the root link hangs
/// from the last. Pitch ±π/2 is the parametrization's singularity.
pub(super) const FLOATING: [(&str, Kind, V3); 6] = [
    ("base_x", Kind::Prismatic, [1.0, 0.0, 0.0]),
    ("base_y", Kind::Prismatic, [0.0, 1.0, 0.0]),
    ("base_z", Kind::Prismatic, [0.0, 0.0, 1.0]),
    ("base_yaw", Kind::Revolute, [0.0, 0.0, 1.0]),
    ("base_pitch", Kind::Revolute, [0.0, 1.0, 0.0]),
    ("base_roll", Kind::Revolute, [1.0, 0.0, 0.0]),
];

pub(super) fn build(
    robot: &Robot,
    locked: &[(String, Span)],
    floating: bool,
    tools: &[crate::parse::ToolFrameDecl],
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
    // Each link's body and its pose in that body's frame (the base's: in
    // the world), for the links' frame outputs.
    let mut link_frames: Vec<Option<(Option<usize>, Pose)>> = vec![None; robot.links.len()];
    while let Some((link, body, pose)) = stack.pop() {
        seen[link] = true;
        link_frames[link] = Some((body, pose));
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
    let outputs = frame_outputs(robot, &bodies, &link_frames, tools, span);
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
        #outputs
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

/// `outputs(...)` of a robot: every link's frame `link_<name>` (its name in
/// snake case, as the coordinates'), in file order; the centre of mass of
/// the moving bodies `com` (Pinocchio's `centerOfMass`, which leaves out
/// the fixed base); and the tool frames, each `frame(name, link, xyz, rpy)`
/// placed as a URDF `<origin>` in its link's frame.
fn frame_outputs(
    robot: &Robot,
    bodies: &[Body],
    link_frames: &[Option<(Option<usize>, Pose)>],
    tools: &[crate::parse::ToolFrameDecl],
    span: Span,
) -> TokenStream {
    // A frame at `pose` in body `body`'s frame (in the world for `None`).
    let frame = |body: Option<usize>, pose: &Pose| -> TokenStream {
        let r_local = (pose.r != I3).then(|| mat_tokens(&pose.r, span));
        let p_local = (pose.p != [0.0; 3]).then(|| vec_tokens(&pose.p, span));
        let (rot, pos) = match body {
            None => (
                r_local.unwrap_or_else(|| quote_spanned!(span=> identity())),
                p_local.unwrap_or_else(|| vec_tokens(&[0.0; 3], span)),
            ),
            Some(b) => {
                let r = format_ident!("r_{}", bodies[b].stem, span = span);
                let p = format_ident!("p_{}", bodies[b].stem, span = span);
                (
                    match r_local {
                        Some(rl) => quote_spanned!(span=> #r * #rl),
                        None => quote_spanned!(span=> #r),
                    },
                    match p_local {
                        Some(pl) => quote_spanned!(span=> #p + #r * #pl),
                        None => quote_spanned!(span=> #p),
                    },
                )
            }
        };
        quote_spanned!(span=> frame(#rot, #pos))
    };
    let mut items: Vec<TokenStream> = Vec::new();
    for (l, link) in robot.links.iter().enumerate() {
        let Some((body, pose)) = &link_frames[l] else {
            continue;
        };
        let name = format_ident!("link_{}", ident_text(&link.name), span = span);
        let f = frame(*body, pose);
        items.push(quote_spanned!(span=> #name = #f));
    }
    let moving: Vec<&Body> = bodies.iter().filter(|b| b.inertial.mass > 0.0).collect();
    let total: f64 = moving.iter().map(|b| b.inertial.mass).sum();
    if total > 0.0 {
        let terms = moving.iter().map(|b| {
            let c = format_ident!("c_{}", b.stem, span = span);
            let m = num(b.inertial.mass / total, span);
            quote_spanned!(span=> #m * #c)
        });
        items.push(quote_spanned!(span=> com = #(#terms)+*));
    }
    for tool in tools {
        // `urdf::apply` refused a link the file lacks.
        let Some(l) = robot.links.iter().position(|l| l.name == tool.link.0) else {
            continue;
        };
        let Some((body, pose)) = &link_frames[l] else {
            continue;
        };
        let placed = pose.then(&Pose {
            r: rpy(&tool.rpy).map(|row| row.map(snap)),
            p: tool.xyz,
        });
        let f = frame(*body, &placed);
        let name = &tool.name;
        items.push(quote_spanned!(span=> #name = #f));
    }
    quote_spanned!(span=> outputs(#(#items),*),)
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
