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

use std::path::PathBuf;

use proc_macro2::{Ident, Span};

use crate::parse::Attr;

mod build;
mod geometry;
mod read;
pub mod rnea;

use build::build;
pub use build::{Tree, limit_items};
use read::{FileError, read_robot};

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
    /// `frame(name, link, xyz, rpy)`: tool frames fixed to links.
    pub tool_frames: Vec<crate::parse::ToolFrameDecl>,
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
    for tool in &decl.tool_frames {
        if !robot.links.iter().any(|l| l.name == tool.link.0) {
            let mut known: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
            known.truncate(40);
            return Err(syn::Error::new(
                tool.link.1,
                format!(
                    "`{written}` has no link `{}` to fix the tool frame `{}` to; its links are: {}",
                    tool.link.0,
                    tool.name,
                    known.join(", ")
                ),
            ));
        }
    }
    let declaration =
        build(&robot, &locked, decl.floating, &decl.tool_frames, span).map_err(file_error)?;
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
    // The robot's frames first, then the outputs the attribute declares.
    let declared = std::mem::take(&mut attr.outputs);
    attr.outputs = parsed.outputs;
    attr.outputs.extend(declared);
    Ok(Some((path, declaration.tree)))
}

#[cfg(test)]
mod tests {
    use super::geometry::{Inertial, mul_v, rpy, snap};
    use super::*;

    fn robot(body: &str) -> String {
        format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{body}\n</robot>\n")
    }

    fn err(text: &str) -> String {
        match read_robot(text).and_then(|r| build(&r, &[], false, &[], Span::call_site())) {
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
        let d = build(&r, &[], false, &[], Span::call_site())
            .unwrap_or_else(|e| panic!("{}", e.message));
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
