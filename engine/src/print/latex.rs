//! LaTeX spellings: names of symbols, function operators, and the rules that
//! keep a command from swallowing the letter after it.

use crate::expr::Func;

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Phi", "Psi", "Omega",
];

/// `theta1` → `\theta_{1}`, `mb` → `m_{b}`, `x` → `x`, `f_left` → `f_{left}`,
/// `theta[3]` → `\theta_{3}`.
pub fn latex_name(name: &str) -> String {
    // An element of an indexed name: `theta[3]` → `\theta_{3}`.
    if let Some(base) = name.strip_suffix(']').and_then(|n| n.split_once('[')) {
        let (base, index) = base;
        let l = latex_name(base);
        return match l.find('_') {
            Some(_) => format!("{{{l}}}_{{{index}}}"),
            None => format!("{l}_{{{index}}}"),
        };
    }
    let (base, sub) = match name.find(|c: char| c == '_' || c.is_ascii_digit()) {
        Some(i) if i > 0 => {
            let rest = &name[i..];
            (&name[..i], rest.trim_start_matches('_'))
        }
        _ => (name, ""),
    };
    let (base, sub) = match base.char_indices().nth(1) {
        // Two-letter names like `mb` read as m with subscript b.
        Some((i, _))
            if sub.is_empty()
                && !GREEK.contains(&base)
                && base.chars().count() == 2
                && !base.starts_with('_') =>
        {
            (&base[..i], &base[i..])
        }
        _ => (base, sub),
    };
    let base = if GREEK.contains(&base) {
        format!("\\{base}")
    } else if base.chars().count() == 1 && base != "_" {
        base.to_string()
    } else {
        // Only a name that starts with `_` has one in its base.
        format!("\\mathrm{{{}}}", base.replace('_', "\\_"))
    };
    if sub.is_empty() {
        base
    } else {
        format!("{base}_{{{}}}", sub.replace('_', "\\_"))
    }
}

/// The letter a LaTeX name is written with, if it is one plain letter
/// (with or without a subscript): `c` for `c`, `c_{1}` and `{c_{x}}_{2}`;
/// `None` for `\theta_{1}` and `\mathrm{mass}`.
pub(super) fn base_letter(latex: &str) -> Option<char> {
    let l = latex.trim_start_matches('{');
    let mut chars = l.chars();
    let c = chars.next()?;
    match chars.next() {
        None | Some('_' | '}' | '^') if c != '\\' => Some(c),
        _ => None,
    }
}

/// The LaTeX operator name of a function written before its argument
/// (`\sin x`), or `None` for `\sqrt{x}` and `e^{x}`.
pub(super) fn operator_name(f: Func) -> Option<&'static str> {
    Some(match f {
        Func::Sin => "\\sin",
        Func::Cos => "\\cos",
        Func::Tan => "\\tan",
        Func::Asin => "\\arcsin",
        Func::Acos => "\\arccos",
        Func::Atan => "\\arctan",
        Func::Sinh => "\\sinh",
        Func::Cosh => "\\cosh",
        Func::Tanh => "\\tanh",
        Func::Ln => "\\ln",
        Func::Sqrt | Func::Exp => return None,
    })
}

/// Where the subscript of a name in LaTeX starts: its first `_` that is not
/// an escaped `\_`.
pub(super) fn subscript_start(latex: &str) -> Option<usize> {
    latex
        .char_indices()
        .find(|&(i, c)| c == '_' && !latex[..i].ends_with('\\'))
        .map(|(i, _)| i)
}

/// A command followed by its argument: `\cos x`, `\cos\theta`. A letter
/// right after a command name would extend the name (`\cosx`), so a space
/// goes between them.
pub(super) fn after_command(command: &str, arg: &str) -> String {
    if arg.starts_with(char::is_alphabetic) {
        format!("{command} {arg}")
    } else {
        format!("{command}{arg}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_in_latex() {
        assert_eq!(latex_name("theta1"), "\\theta_{1}");
        assert_eq!(latex_name("mb"), "m_{b}");
        assert_eq!(latex_name("x"), "x");
        assert_eq!(latex_name("f_left"), "f_{left}");
        assert_eq!(latex_name("mass"), "\\mathrm{mass}");
    }

    #[test]
    fn base_letters() {
        for (name, letter) in [
            ("c", Some('c')),
            ("c1", Some('c')),
            ("cx", Some('c')),
            ("c_x[2]", Some('c')),
            ("c[2]", Some('c')),
            ("theta1", None),
            ("cat", None),
            ("_c", None),
        ] {
            assert_eq!(base_letter(&latex_name(name)), letter, "{name}");
        }
    }
}
