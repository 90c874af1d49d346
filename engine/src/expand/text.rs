//! The equations as text: `EQUATIONS`, `EQUATIONS_LATEX` and the text of
//! each entry of M and f (`MASS_MATRIX_TEXT`, `FORCING_TEXT`), all from
//! [`crate::print`], with one choice of shared names ([`Shared`]) so that
//! `c₃` means the same in all of them.

use super::derive::Derived;
use super::model::Model;
use crate::expr::Id;
use crate::print::{Names, Shared, Sheet, Style};

/// Which expression a line of `EQUATIONS` is: its left-hand side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Label {
    Kinetic,
    Potential,
    Force(usize),
    Mass(usize, usize),
    /// After the nonzero entries of a sparse M (see `expand/mass.rs`): the
    /// line saying that all other entries are 0.
    MassRest,
    Forcing(usize),
    /// A holonomic constraint φᵢ = 0 (row i of the stack).
    Holonomic(usize),
    /// A velocity constraint ψᵢ = Aᵢ q̇ + bᵢ = 0 (row i of the stack).
    Velocity(usize),
    /// Entry `entry` of output `output`'s value (see
    /// `Output::entry_label`), written by [`Derived::label_text`].
    Output(usize, usize),
}

impl Label {
    /// `T`, `Q[0]`, `M[0][1]`; in LaTeX `T`, `Q_{1}`, `M_{12}` (`M_{10,11}`
    /// once an index has two digits).
    fn write(self, style: Style, n: usize) -> String {
        match (self, style) {
            (Label::Kinetic, _) => "T".into(),
            (Label::Potential, _) => "V".into(),
            (Label::Force(i), Style::Text) => format!("Q[{i}]"),
            (Label::Mass(i, j), Style::Text) => format!("M[{i}][{j}]"),
            (Label::Forcing(i), Style::Text) => format!("f[{i}]"),
            (Label::Force(i), Style::Latex) => format!("Q_{{{}}}", i + 1),
            (Label::Mass(i, j), Style::Latex) if n < 10 => format!("M_{{{}{}}}", i + 1, j + 1),
            (Label::Mass(i, j), Style::Latex) => format!("M_{{{},{}}}", i + 1, j + 1),
            (Label::MassRest, Style::Text) => "all other entries of M are 0".into(),
            (Label::MassRest, Style::Latex) => {
                "&\\text{all other entries of } M \\text{ are } 0".into()
            }
            (Label::Forcing(i), Style::Latex) => format!("f_{{{}}}", i + 1),
            (Label::Holonomic(i), Style::Text) => format!("phi[{i}]"),
            (Label::Velocity(i), Style::Text) => format!("psi[{i}]"),
            (Label::Holonomic(i), Style::Latex) => format!("\\phi_{{{}}}", i + 1),
            (Label::Velocity(i), Style::Latex) => format!("\\psi_{{{}}}", i + 1),
            (Label::Output(..), _) => unreachable!("an output's label is `Derived::label_text`'s"),
        }
    }
}

/// The entry texts the generated code writes.
pub(super) struct EntryTexts {
    /// For a sparse layout, the nonzero entries of M's upper triangle,
    /// `(i, j, text)`.
    pub upper: Vec<(usize, usize, String)>,
    /// For a sparse layout, the text of 0.
    pub zero: String,
    /// For a dense layout, every entry of M (for a sparse one `None`:
    /// nothing N² is made).
    pub dense: Option<Vec<Vec<String>>>,
    /// Each entry of f.
    pub forcing: Vec<String>,
}

/// The names of the symbols, owned.
struct OwnedNames {
    params: Vec<String>,
    coords: Vec<String>,
    inputs: Vec<String>,
}

impl OwnedNames {
    fn names(&self) -> Names<'_> {
        Names {
            params: &self.params,
            coords: &self.coords,
            inputs: &self.inputs,
        }
    }
}

impl Derived {
    /// A line's left-hand side: [`Label::write`], or an output's entry
    /// (`tip[0]`; in LaTeX `\mathrm{tip}_{1}`, `\mathrm{tool}.R_{12}`).
    fn label_text(&self, label: Label, style: Style) -> String {
        let n = self.equations.forcing.len();
        match label {
            Label::Output(o, e) => {
                let text = self.outputs[o].entry_label(e);
                match style {
                    Style::Text => text,
                    Style::Latex => {
                        let (head, index) = text.split_once('[').unwrap_or((&text, ""));
                        let (base, member) = head.split_once('.').unwrap_or((head, ""));
                        let base = format!("\\mathrm{{{}}}", base.replace('_', "\\_"));
                        let member = if member.is_empty() {
                            String::new()
                        } else {
                            format!(".{member}")
                        };
                        let index: Vec<usize> = index
                            .split(['[', ']'])
                            .filter_map(|x| x.parse::<usize>().ok())
                            .map(|x| x + 1)
                            .collect();
                        match index.as_slice() {
                            [] => format!("{base}{member}"),
                            [i] => format!("{base}{member}_{{{i}}}"),
                            [i, j] => format!("{base}{member}_{{{i},{j}}}"),
                            _ => format!("{base}{member}"),
                        }
                    }
                }
            }
            other => other.write(style, n),
        }
    }

    fn owned_names(&self) -> OwnedNames {
        OwnedNames {
            params: Model::strings(&self.model.params),
            coords: Model::strings(&self.model.coords),
            inputs: Model::strings(&self.model.inputs),
        }
    }

    /// The lines of `EQUATIONS` in order: T, V, Q, the upper triangle of M
    /// (for a sparse layout its nonzero entries, then "all other entries of
    /// M are 0"), f, and the constraints (φᵢ for holonomic rows, ψᵢ = Aᵢ q̇
    /// + bᵢ for velocity rows, each `= 0`), if any.
    fn labelled(&self) -> Vec<(Label, Id)> {
        let eq = &self.equations;
        let n = eq.forcing.len();
        let mut lines = vec![
            (Label::Kinetic, eq.kinetic),
            (Label::Potential, eq.potential),
        ];
        lines.extend((0..n).map(|i| (Label::Force(i), eq.forces[i])));
        if self.mass_layout().is_sparse() {
            lines.extend(eq.mass.upper().map(|(i, j, id)| (Label::Mass(i, j), id)));
            lines.push((Label::MassRest, eq.mass.zero()));
        } else {
            for i in 0..n {
                lines.extend((i..n).map(|j| (Label::Mass(i, j), eq.mass[(i, j)])));
            }
        }
        lines.extend((0..n).map(|i| (Label::Forcing(i), eq.forcing[i])));
        if let Some(c) = &self.constraints {
            for (i, &w) in c.velocity_level.iter().enumerate() {
                lines.push(if i < c.holonomic {
                    (Label::Holonomic(i), c.residual[i])
                } else {
                    (Label::Velocity(i), w)
                });
            }
        }
        for (o, output) in self.outputs.iter().enumerate() {
            lines.extend(
                output
                    .value
                    .iter()
                    .enumerate()
                    .map(|(e, &id)| (Label::Output(o, e), id)),
            );
        }
        lines
    }

    /// The names of the shared subexpressions of the equations' lines.
    pub fn shared_names(&self) -> Shared {
        let owned = self.owned_names();
        let roots: Vec<Id> = self.labelled().into_iter().map(|(_, id)| id).collect();
        Shared::choose(&self.graph, &owned.names(), &roots)
    }

    /// The text of each entry of M (both triangles) and of f, each on its
    /// own: as [`Derived::equations_text`] prints it in `Style::Text`, with
    /// the definitions of the names it uses after it (`…, where c₁ = …;
    /// c₂ = …`) if it uses any.
    pub fn entry_texts(&self) -> (Vec<Vec<String>>, Vec<String>) {
        let owned = self.owned_names();
        let names = owned.names();
        let shared = self.shared_names();
        let sheet = Sheet::new(&self.graph, &names, &shared, Style::Text);
        let eq = &self.equations;
        let mass = eq
            .mass
            .to_dense()
            .iter()
            .map(|row| row.iter().map(|&id| sheet.entry(id)).collect())
            .collect();
        (mass, self.forcing_texts(&sheet))
    }

    /// The text of each f entry, as in [`Derived::entry_texts`].
    fn forcing_texts(&self, sheet: &Sheet) -> Vec<String> {
        self.equations
            .forcing
            .iter()
            .map(|&id| sheet.entry(id))
            .collect()
    }

    /// The texts of `MASS_MATRIX_TEXT` and `FORCING_TEXT` as the generated
    /// code writes them (see [`EntryTexts`]).
    pub(super) fn mass_entry_texts(&self) -> EntryTexts {
        let owned = self.owned_names();
        let names = owned.names();
        let shared = self.shared_names();
        let sheet = Sheet::new(&self.graph, &names, &shared, Style::Text);
        let mass = &self.equations.mass;
        let forcing = self.forcing_texts(&sheet);
        if self.mass_layout().is_sparse() {
            EntryTexts {
                upper: mass
                    .upper()
                    .map(|(i, j, id)| (i, j, sheet.entry(id)))
                    .collect(),
                zero: sheet.entry(mass.zero()),
                dense: None,
                forcing,
            }
        } else {
            let dense = mass
                .to_dense()
                .iter()
                .map(|row| row.iter().map(|&id| sheet.entry(id)).collect())
                .collect();
            EntryTexts {
                upper: Vec::new(),
                zero: String::new(),
                dense: Some(dense),
                forcing,
            }
        }
    }

    /// Each constraint on its own, as `EQUATIONS` prints it: `phi[0] = …`,
    /// `psi[2] = …` (each `= 0`), with the shared names it uses defined after it.
    pub fn constraint_texts(&self) -> Vec<String> {
        let owned = self.owned_names();
        let names = owned.names();
        let shared = self.shared_names();
        let sheet = Sheet::new(&self.graph, &names, &shared, Style::Text);
        self.labelled()
            .into_iter()
            .filter(|(l, _)| matches!(l, Label::Holonomic(_) | Label::Velocity(_)))
            .map(|(l, id)| format!("{} = {}", self.label_text(l, Style::Text), sheet.entry(id)))
            .collect()
    }

    /// The equations as text (`style = Text`) or LaTeX (an `aligned`
    /// environment): T, V, Q, the upper triangle of M and f, one per line,
    /// each shared name's definition on a line before the first that uses
    /// it.
    pub fn equations_text(&self, style: Style) -> String {
        let owned = self.owned_names();
        let names = owned.names();
        let shared = self.shared_names();
        let sheet = Sheet::new(&self.graph, &names, &shared, style);
        let n = self.equations.forcing.len();
        let eq = match style {
            Style::Text => " = ",
            Style::Latex => " &= ",
        };
        let mut lines = Vec::new();
        for (r, (label, id)) in self.labelled().into_iter().enumerate() {
            for k in shared.introduced_by(r) {
                lines.push(format!("{}{eq}{}", sheet.name(k), sheet.definition(k)));
            }
            lines.push(match label {
                Label::MassRest => label.write(style, n),
                _ => format!("{}{eq}{}", self.label_text(label, style), sheet.line(id)),
            });
        }
        match style {
            Style::Text => lines.join("\n"),
            Style::Latex => format!(
                "\\begin{{aligned}}\n{}\n\\end{{aligned}}",
                lines.join(" \\\\\n")
            ),
        }
    }

    /// The lines of `EQUATIONS` whose left-hand side starts with one of
    /// `prefixes` (`"M["`, `"f["`), preceded by the definitions of every
    /// shared name they use, in order: a self-contained excerpt for a
    /// method's documentation.
    pub fn equations_excerpt(&self, prefixes: &[&str]) -> String {
        let owned = self.owned_names();
        let names = owned.names();
        let shared = self.shared_names();
        let sheet = Sheet::new(&self.graph, &names, &shared, Style::Text);
        let chosen: Vec<(Label, String, Id)> = self
            .labelled()
            .into_iter()
            .map(|(label, id)| (label, self.label_text(label, Style::Text), id))
            .filter(|(label, lhs, _)| {
                prefixes
                    .iter()
                    .any(|p| lhs.starts_with(p) || (*label == Label::MassRest && *p == "M["))
            })
            .collect();
        let mut used: Vec<usize> = chosen
            .iter()
            .flat_map(|&(_, _, id)| {
                let mut u = shared.used_by(&self.graph, id);
                u.extend(shared.number(id));
                u
            })
            .collect();
        used.sort_unstable();
        used.dedup();
        let defs = used
            .into_iter()
            .map(|k| format!("{} = {}", sheet.name(k), sheet.definition(k)));
        let lines = chosen.iter().map(|(label, lhs, id)| match label {
            Label::MassRest => lhs.clone(),
            _ => format!("{lhs} = {}", sheet.line(*id)),
        });
        defs.chain(lines).collect::<Vec<_>>().join("\n")
    }
}
