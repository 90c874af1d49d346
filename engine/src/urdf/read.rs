//! Reading a URDF file (roxmltree) into links and joints, every error with
//! its line.

use super::geometry::{Inertial, Pose, V3, inertia_defect, rpy, snap};

/// The tolerance of the inertia checks, times the tensor's trace: 1e-6,
/// what rounding each moment to six significant digits can cost a sum of
/// two of them (a thin rod's I₁ + I₂ = I₃ exactly, written to six digits).
pub(super) const INERTIA_TOLERANCE: f64 = 1e-6;

/// A joint type as the dynamics see it (`continuous` is `Revolute`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Kind {
    Revolute,
    Prismatic,
    Fixed,
}

#[derive(Debug)]
pub(super) struct Joint {
    pub(super) name: String,
    pub(super) line: u32,
    pub(super) kind: Kind,
    pub(super) parent: String,
    pub(super) child: String,
    pub(super) origin: Pose,
    pub(super) axis: V3,
    pub(super) damping: f64,
    /// `[lower, upper, effort, velocity]` of `<limit>`.
    pub(super) limits: [f64; 4],
    /// (joint, multiplier, offset)
    pub(super) mimic: Option<(String, f64, f64, u32)>,
}

#[derive(Debug)]
pub(super) struct Link {
    pub(super) name: String,
    pub(super) line: u32,
    pub(super) inertial: Option<Inertial>,
}

/// A robot read from a URDF file.
#[derive(Debug)]
pub(super) struct Robot {
    pub(super) links: Vec<Link>,
    pub(super) joints: Vec<Joint>,
}

/// An error in the file, at a line.
pub(super) struct FileError {
    pub(super) line: u32,
    pub(super) message: String,
}

pub(super) fn at(line: u32, message: impl Into<String>) -> FileError {
    FileError {
        line,
        message: message.into(),
    }
}

/// The line numbers of a text: where each line starts, found in one pass,
/// so the line of an element is a binary search (roxmltree's
/// `text_pos_at` rescans the text from its start at every call, which made
/// a file of many elements quadratic to read).
pub(super) struct Lines {
    /// Byte offset of the start of each line, the first 0.
    starts: Vec<usize>,
}

impl Lines {
    pub(super) fn new(text: &str) -> Lines {
        let mut starts = vec![0];
        starts.extend(
            text.bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i + 1),
        );
        Lines { starts }
    }

    /// The 1-based line of byte offset `pos`.
    pub(super) fn row(&self, pos: usize) -> u32 {
        let line = self.starts.partition_point(|&s| s <= pos);
        u32::try_from(line).unwrap_or(u32::MAX)
    }
}

pub(super) fn line_of(doc: &Lines, node: roxmltree::Node) -> u32 {
    doc.row(node.range().start)
}

pub(super) fn numbers<const K: usize>(
    doc: &Lines,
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

pub(super) fn number(
    doc: &Lines,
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

pub(super) fn child<'a, 'i>(
    node: roxmltree::Node<'a, 'i>,
    tag: &str,
) -> Option<roxmltree::Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(tag))
}

pub(super) fn name_of(doc: &Lines, node: roxmltree::Node) -> Result<String, FileError> {
    node.attribute("name").map(str::to_owned).ok_or_else(|| {
        at(
            line_of(doc, node),
            format!("`<{}>` has no `name`", node.tag_name().name()),
        )
    })
}

pub(super) fn pose(doc: &Lines, node: roxmltree::Node) -> Result<Pose, FileError> {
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

pub(super) fn read_robot(text: &str) -> Result<Robot, FileError> {
    let xml = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        at(pos.row, format!("not well-formed XML: {e}"))
    })?;
    let doc = Lines::new(text);
    let root = xml.root_element();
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
                    let inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
                    if let Some(why) = inertia_defect(&inertia, INERTIA_TOLERANCE) {
                        return Err(at(line_of(&doc, t), format!("link `{name}`: {why}")));
                    }
                    let local = Inertial {
                        mass,
                        com: [0.0; 3],
                        inertia,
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
                // Scaled by its largest entry first, so `1e200 0 0` (whose
                // squares overflow) and `1e-200 0 0` (whose squares
                // underflow) are the x axis.
                let big = axis.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                if big == 0.0 {
                    return Err(at(line, format!("joint `{name}`: the axis is zero")));
                }
                let scaled = axis.map(|x| x / big);
                let n = scaled.iter().map(|x| x * x).sum::<f64>().sqrt();
                axis = scaled.map(|x| snap(x / n));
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

#[cfg(test)]
mod tests {
    use super::Lines;

    #[test]
    fn lines_agree_with_roxmltree() {
        let text = "<a>\n<b/>\n\n<c>\r\n<d/></c>\n</a>";
        let doc = roxmltree::Document::parse(text).expect("xml");
        let lines = Lines::new(text);
        for pos in 0..=text.len() {
            assert_eq!(lines.row(pos), doc.text_pos_at(pos).row, "{pos}");
        }
    }
}
