//! The equations as text: `EQUATIONS`, `EQUATIONS_LATEX` and the text of
//! each entry of M and f (`MASS_MATRIX_TEXT`, `FORCING_TEXT`), all from
//! [`crate::print`].

use super::derive::Derived;
use super::model::Model;
use crate::expr::Id;
use crate::print::{self, Names, Style};

impl Derived {
    fn names_owned(&self) -> (Vec<String>, Vec<String>, Vec<String>) {
        (
            Model::strings(&self.model.params),
            Model::strings(&self.model.coords),
            Model::strings(&self.model.inputs),
        )
    }

    /// The text of each entry of M (both triangles) and of f, as
    /// [`Derived::equations_text`] prints them in `Style::Text`.
    pub fn entry_texts(&self) -> (Vec<Vec<String>>, Vec<String>) {
        let (params, coords, inputs) = self.names_owned();
        let names = Names {
            params: &params,
            coords: &coords,
            inputs: &inputs,
        };
        let pr = |id: &Id| print::print(&self.graph, &names, *id, Style::Text);
        let eq = &self.equations;
        let mass = eq
            .mass
            .iter()
            .map(|row| row.iter().map(pr).collect())
            .collect();
        (mass, eq.forcing.iter().map(pr).collect())
    }

    /// The equations as text (`style = Text`) or LaTeX.
    pub fn equations_text(&self, style: Style) -> String {
        let (params, coords, inputs) = self.names_owned();
        let names = Names {
            params: &params,
            coords: &coords,
            inputs: &inputs,
        };
        let g = &self.graph;
        let eq = &self.equations;
        let pr = |id: Id| print::print(g, &names, id, style);
        let n = coords.len();
        let mut lines = Vec::new();
        match style {
            Style::Text => {
                lines.push(format!("T = {}", pr(eq.kinetic)));
                lines.push(format!("V = {}", pr(eq.potential)));
                for i in 0..n {
                    lines.push(format!("Q[{i}] = {}", pr(eq.forces[i])));
                }
                for i in 0..n {
                    for j in i..n {
                        lines.push(format!("M[{i}][{j}] = {}", pr(eq.mass[i][j])));
                    }
                }
                for i in 0..n {
                    lines.push(format!("f[{i}] = {}", pr(eq.forcing[i])));
                }
                lines.join("\n")
            }
            Style::Latex => {
                lines.push(format!("T &= {}", pr(eq.kinetic)));
                lines.push(format!("V &= {}", pr(eq.potential)));
                for i in 0..n {
                    lines.push(format!("Q_{{{}}} &= {}", i + 1, pr(eq.forces[i])));
                }
                for i in 0..n {
                    for j in i..n {
                        lines.push(format!("M_{{{}{}}} &= {}", i + 1, j + 1, pr(eq.mass[i][j])));
                    }
                }
                for i in 0..n {
                    lines.push(format!("f_{{{}}} &= {}", i + 1, pr(eq.forcing[i])));
                }
                format!(
                    "\\begin{{aligned}}\n{}\n\\end{{aligned}}",
                    lines.join(" \\\\\n")
                )
            }
        }
    }
}
