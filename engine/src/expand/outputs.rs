//! Kinematics outputs: `outputs(tip, tool = frame(R, p), ...)`.
//!
//! Each output is lowered in the scope of the attribute's `let`s, after
//! them, into a flat list of DAG values (a matrix column by column, a frame
//! as its rotation column by column then its position), and, for an output
//! of (t, q), differentiated in the DAG:
//!
//! - the Jacobian ∂y/∂qₖ (a frame: ∂p/∂qₖ over ∂ω/∂q̇ₖ, the world-aligned
//!   geometric Jacobian; ω = `space_angular_velocity(R)`);
//! - the velocity D y = J q̇ + ∂y/∂t along the motion (a frame: ṗ, ω);
//! - the bias acceleration D(D y) at q̈ = 0 = J̇ q̇ + 2 ∂J/∂t q̇ + ∂²y/∂t²
//!   (a frame: p̈, ω̇ at q̈ = 0, the classical acceleration).
//!
//! An output that depends on q̇ has a value only. The generated methods
//! (`name`, `name_velocity`, `name_jacobian`, `name_bias_acceleration`)
//! and `impl Outputs<N>` are written here from those lists; the runtime's
//! `kinematics` module holds the conventions (WORLD, LOCAL,
//! LOCAL_WORLD_ALIGNED) that frames are expressed in.

use std::collections::HashSet;

use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};
use syn::Expr;

use super::codegen::velocity_names;
use super::derive::Derived;
use super::methods::{Args, METHODS};
use super::model::Errors;
use super::signature::{Side, Signatures, doc_attrs, lit};
use crate::emit::{Program, Renderer};
use crate::expr::{Id, Kinds, Sym};
use crate::lower::{Lowerer, Value};
use crate::parse::OutputDecl;

/// What an output is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputShape {
    /// One number.
    Scalar,
    /// A vector of this many entries.
    Vector(usize),
    /// A matrix of (rows, columns).
    Matrix(usize, usize),
    /// A rotation and a position.
    Frame,
}

impl OutputShape {
    /// The rows of the Jacobian, and the numbers of the velocity and the
    /// bias: the value's, or 6 for a frame.
    pub fn rate_len(self) -> usize {
        match self {
            OutputShape::Scalar => 1,
            OutputShape::Vector(n) => n,
            OutputShape::Matrix(r, c) => r * c,
            OutputShape::Frame => 6,
        }
    }

    fn describe(self) -> String {
        match self {
            OutputShape::Scalar => "a scalar".into(),
            OutputShape::Vector(n) => format!("a {n}-vector"),
            OutputShape::Matrix(r, c) => format!("a {r}×{c} matrix"),
            OutputShape::Frame => "a frame (rotation and position)".into(),
        }
    }
}

/// The derivatives of an output of (t, q).
#[derive(Debug, Clone)]
pub struct Rates {
    /// ∂y/∂q, rate_len × N, column by column.
    pub jacobian: Vec<Id>,
    /// J q̇ + ∂y/∂t.
    pub velocity: Vec<Id>,
    /// The acceleration at q̈ = 0.
    pub bias: Vec<Id>,
}

/// One derived output.
#[derive(Debug, Clone)]
pub struct Output {
    /// Its name (and the span errors about it point at).
    pub name: Ident,
    /// Its shape.
    pub shape: OutputShape,
    /// The value, flat: a matrix column by column, a frame's rotation
    /// column by column then its position.
    pub value: Vec<Id>,
    /// Its derivatives; `None` for an output that depends on q̇.
    pub rates: Option<Rates>,
}

impl Output {
    /// The names of the methods generated for it.
    pub fn method_names(&self) -> Vec<String> {
        let n = self.name.to_string();
        match self.rates {
            None => vec![n],
            Some(_) => vec![
                n.clone(),
                format!("{n}_velocity"),
                format!("{n}_jacobian"),
                format!("{n}_bias_acceleration"),
            ],
        }
    }

    /// The label of entry `k` of the value in `EQUATIONS`: `tip`, `tip[1]`,
    /// `a[0][1]`, `tool.R[0][2]`, `tool.p[1]`.
    pub fn entry_label(&self, k: usize) -> String {
        let name = &self.name;
        match self.shape {
            OutputShape::Scalar => name.to_string(),
            OutputShape::Vector(_) => format!("{name}[{k}]"),
            OutputShape::Matrix(r, _) => format!("{name}[{}][{}]", k % r, k / r),
            OutputShape::Frame if k < 9 => format!("{name}.R[{}][{}]", k % 3, k / 3),
            OutputShape::Frame => format!("{name}.p[{}]", k - 9),
        }
    }
}

/// Names an output may not take: the generated methods of the table and
/// of the prepared calls, and the methods of the runtime's `System` and
/// `Outputs` traits (an inherent method of that name would hide them).
const RESERVED: &[&str] = &[
    "prepared_values",
    "accelerations_and_forces_prepared",
    "accelerations_and_forces_deferred",
    "mass_matrix_entry_text",
    "forcing_entry_text",
    "write_output",
    "output_index",
    "output_spec",
    "output_into",
    "output_value",
    "output_velocity",
    "output_jacobian",
    "output_bias_acceleration",
    "frame_pose",
    "frame_velocity",
    "frame_jacobian",
    "frame_bias_acceleration",
    "frame_poses",
    "FRAME_POSES",
];

fn is_frame_call(low: &Lowerer<'_>, e: &Expr) -> Option<(syn::ExprCall, Span)> {
    let Expr::Call(call) = e else { return None };
    let Expr::Path(p) = &*call.func else {
        return None;
    };
    let ident = p.path.get_ident()?;
    (ident == "frame" && !low.is_bound("frame")).then(|| (call.clone(), ident.span()))
}

/// Lowers and differentiates every output, errors collected at their
/// tokens; `n` is the number of coordinates.
pub(super) fn lower_outputs(
    low: &mut Lowerer<'_>,
    decls: &[OutputDecl],
    n: usize,
    errors: &mut Errors,
) -> Vec<Output> {
    let mut outputs = Vec::new();
    for decl in decls {
        match lower_output(low, decl, n) {
            Ok(Some(o)) => outputs.push(o),
            Ok(None) => {}
            Err(e) => errors.push(e),
        }
    }
    check_names(&outputs, errors);
    outputs
}

fn lower_output(low: &mut Lowerer<'_>, decl: &OutputDecl, n: usize) -> syn::Result<Option<Output>> {
    let expr = decl.expression();
    let name = decl.name.clone();
    if let Some((call, _)) = is_frame_call(low, &expr) {
        return lower_frame(low, name, &call, n).map(Some);
    }
    let value = low.lower(&expr)?;
    let (shape, flat) = match value {
        Value::Scalar(id) => (OutputShape::Scalar, vec![id]),
        Value::Vector(v) if !v.is_empty() => (OutputShape::Vector(v.len()), v),
        Value::Matrix(m) => {
            let flat = (0..m.cols)
                .flat_map(|j| (0..m.rows).map(move |i| (i, j)))
                .map(|(i, j)| m.entries[i * m.cols + j])
                .collect();
            (OutputShape::Matrix(m.rows, m.cols), flat)
        }
        other => {
            return Err(syn::Error::new_spanned(
                &expr,
                format!(
                    "an output is a scalar, a vector, a matrix or `frame(rotation, position)`; \
                     `{name}` is a {}",
                    other.kind()
                ),
            ));
        }
    };
    check_arguments(low, &flat, &expr, &name)?;
    let moving = flat.iter().any(|&x| low.g.kinds(x).has(Kinds::VEL));
    let rates = if moving {
        None
    } else {
        let tangent = low.d.along_motion(low.g, n);
        let mut jacobian = Vec::with_capacity(flat.len() * n);
        for k in 0..n {
            for &y in &flat {
                jacobian.push(low.d.partial(low.g, y, Sym::Coord(k as u32)));
            }
        }
        let velocity: Vec<Id> = flat
            .iter()
            .map(|&y| low.d.derive(low.g, y, tangent))
            .collect();
        let bias = velocity
            .iter()
            .map(|&y| low.d.derive(low.g, y, tangent))
            .collect();
        Some(Rates {
            jacobian,
            velocity,
            bias,
        })
    };
    Ok(Some(Output {
        name,
        shape,
        value: flat,
        rates,
    }))
}

/// An output is a function of t, q (and q̇): not of an input, nor of an
/// integration variable.
fn check_arguments(low: &Lowerer<'_>, flat: &[Id], at: &Expr, name: &Ident) -> syn::Result<()> {
    let kinds = flat.iter().fold(0u8, |k, &x| k | low.g.kinds(x).0);
    let kinds = Kinds(kinds);
    if kinds.has(Kinds::INPUT) {
        return Err(syn::Error::new_spanned(
            at,
            format!(
                "the output `{name}` depends on an input: an output is a function of t, q and \
                 q̇, which its methods take"
            ),
        ));
    }
    if kinds.has(Kinds::VAR) {
        return Err(syn::Error::new_spanned(
            at,
            format!("an integration variable is left in the output `{name}`"),
        ));
    }
    Ok(())
}

/// `frame(rotation, position)`.
fn lower_frame(
    low: &mut Lowerer<'_>,
    name: Ident,
    call: &syn::ExprCall,
    n: usize,
) -> syn::Result<Output> {
    let args: Vec<&Expr> = call.args.iter().collect();
    let [r_expr, p_expr] = args[..] else {
        return Err(syn::Error::new_spanned(
            call,
            format!(
                "`frame` takes a rotation and a position, `frame(R, p)`; found {} argument{}",
                args.len(),
                if args.len() == 1 { "" } else { "s" }
            ),
        ));
    };
    let rotation = match low.lower(r_expr)? {
        Value::Matrix(m) if (m.rows, m.cols) == (3, 3) => m,
        other => {
            return Err(syn::Error::new_spanned(
                r_expr,
                format!(
                    "not a rotation: the first argument of `frame` is a 3×3 rotation matrix, \
                     found a {}",
                    other.kind()
                ),
            ));
        }
    };
    let position = match low.lower(p_expr)? {
        Value::Vector(v) if v.len() == 3 => v,
        other => {
            return Err(syn::Error::new_spanned(
                p_expr,
                format!(
                    "the second argument of `frame` is the origin's position, a 3-vector; \
                     found a {}",
                    other.kind()
                ),
            ));
        }
    };
    let mut flat: Vec<Id> = (0..3)
        .flat_map(|j| (0..3).map(move |i| (i, j)))
        .map(|(i, j)| rotation.entries[i * 3 + j])
        .collect();
    flat.extend(&position);
    let whole: Expr = Expr::Call(call.clone());
    check_arguments(low, &flat, &whole, &name)?;
    if flat.iter().any(|&x| low.g.kinds(x).has(Kinds::VEL)) {
        return Err(syn::Error::new_spanned(
            &whole,
            format!(
                "the frame `{name}` depends on a velocity: a frame is a pose of t and q, whose \
                 velocity its methods derive"
            ),
        ));
    }
    // ω in world axes, checked to be a rotation as `space_angular_velocity`
    // checks it (its errors at the rotation's tokens).
    let omega_call: Expr = syn::parse_quote!(space_angular_velocity(#r_expr));
    let omega = match low.lower(&omega_call)? {
        Value::Vector(w) if w.len() == 3 => w,
        _ => unreachable!("an angular velocity is a 3-vector"),
    };
    let tangent = low.d.along_motion(low.g, n);
    let mut jacobian = Vec::with_capacity(6 * n);
    for k in 0..n {
        for &p in &position {
            jacobian.push(low.d.partial(low.g, p, Sym::Coord(k as u32)));
        }
        for &w in &omega {
            jacobian.push(low.d.partial(low.g, w, Sym::Vel(k as u32)));
        }
    }
    let mut velocity: Vec<Id> = position
        .iter()
        .map(|&p| low.d.derive(low.g, p, tangent))
        .collect();
    velocity.extend(&omega);
    let bias = velocity
        .iter()
        .map(|&y| low.d.derive(low.g, y, tangent))
        .collect();
    Ok(Output {
        name,
        shape: OutputShape::Frame,
        value: flat,
        rates: Some(Rates {
            jacobian,
            velocity,
            bias,
        }),
    })
}

/// Every generated name once: an output's methods clash neither with the
/// table's, nor with the traits', nor with another output's.
fn check_names(outputs: &[Output], errors: &mut Errors) {
    let mut taken: Vec<(String, usize)> = Vec::new();
    for (k, o) in outputs.iter().enumerate() {
        // One error per output: its first method that clashes.
        let clash = o.method_names().into_iter().find_map(|method| {
            if METHODS.iter().any(|m| m.name == method) || RESERVED.contains(&method.as_str()) {
                return Some(format!(
                    "the output `{}` would generate the method `{method}`, which \
                     `#[lagrangian]` already generates: rename the output",
                    o.name
                ));
            }
            let (_, other) = taken.iter().find(|(m, _)| *m == method)?;
            let other = &outputs[*other].name;
            Some(if *other == o.name {
                format!("the output `{other}` is declared twice")
            } else {
                format!(
                    "the output `{}` would generate the method `{method}`, which the output \
                     `{other}` generates too: rename one of them",
                    o.name
                )
            })
        });
        match clash {
            Some(msg) => errors.push(syn::Error::new(o.name.span(), msg)),
            None => taken.extend(o.method_names().into_iter().map(|m| (m, k))),
        }
    }
}

/// What a generated output method computes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Part {
    Value,
    Velocity,
    Jacobian,
    Bias,
}

impl Derived {
    /// The roots of output `o`'s method `part`: for a frame's velocity,
    /// Jacobian and bias the pose first (and for the bias the velocity),
    /// which expressing them in another convention reads.
    fn output_roots(o: &Output, part: Part) -> Vec<Id> {
        let rates = o.rates.as_ref();
        let rate = |f: fn(&Rates) -> &Vec<Id>| rates.map(f).cloned().unwrap_or_default();
        let own = match part {
            Part::Value => return o.value.clone(),
            Part::Velocity => rate(|r| &r.velocity),
            Part::Jacobian => rate(|r| &r.jacobian),
            Part::Bias => rate(|r| &r.bias),
        };
        if o.shape != OutputShape::Frame {
            return own;
        }
        let mut roots = o.value.clone();
        if part == Part::Bias {
            roots.extend(rate(|r| &r.velocity));
        }
        roots.extend(own);
        roots
    }

    /// The programs of every output method, for inspection (op counts):
    /// `(method name, program)`.
    pub fn output_programs(&self) -> Vec<(String, Program)> {
        let mut out = Vec::new();
        for o in &self.outputs {
            let parts: &[Part] = match o.rates {
                None => &[Part::Value],
                Some(_) => &[Part::Value, Part::Velocity, Part::Jacobian, Part::Bias],
            };
            for (&part, name) in parts.iter().zip(o.method_names()) {
                let roots = Self::output_roots(o, part);
                out.push((name, Program::optimized(&self.graph, &roots)));
            }
        }
        out
    }

    /// The inherent methods of the outputs and `impl Outputs<N>`.
    pub(super) fn output_items(&self, sigs: &Signatures) -> (TokenStream, TokenStream) {
        let mut methods = TokenStream::new();
        for o in &self.outputs {
            methods.extend(self.output_method(o, Part::Value, sigs));
            if o.rates.is_some() {
                for part in [Part::Velocity, Part::Jacobian, Part::Bias] {
                    methods.extend(self.output_method(o, part, sigs));
                }
            }
        }
        methods.extend(self.frame_poses_method(sigs));
        // The kinematics types are the runtime's `std` modules: a `no_std`
        // build of the facade drops these items (`__private::if_std`).
        let krate = &sigs.krate;
        let outputs_impl = self.outputs_impl(sigs);
        let methods = if methods.is_empty() {
            methods
        } else {
            quote!(#krate::__private::if_std! { #methods })
        };
        (
            methods,
            quote!(#krate::__private::if_std! { #outputs_impl }),
        )
    }

    /// `frame_poses(t, q)`: the pose of every frame output of (t, q) from
    /// one program, so the chain of rotations and positions the frames share
    /// (a robot's links) is computed once, as forward kinematics does;
    /// `FRAME_POSES` names them. Nothing when there is no such frame.
    fn frame_poses_method(&self, sigs: &Signatures) -> TokenStream {
        let frames: Vec<&Output> = self
            .outputs
            .iter()
            .filter(|o| o.shape == OutputShape::Frame && o.rates.is_some())
            .collect();
        if frames.is_empty() {
            return TokenStream::new();
        }
        let Signatures { na, krate, .. } = sigs;
        let kin = quote!(#krate::__private::kinematics);
        let roots: Vec<Id> = frames
            .iter()
            .flat_map(|o| o.value.iter().copied())
            .collect();
        let (stmts, outs, params) = self.render_roots(&roots, Args::Positions, sigs);
        let columns = |xs: &[TokenStream]| {
            let cols = xs.chunks(3).map(|c| quote!([#(#c),*]));
            quote!(#na::ArrayStorage([#(#cols),*]))
        };
        let poses = outs.chunks(12).map(|pose| {
            let (r, p) = pose.split_at(9);
            let (rs, ps) = (columns(r), columns(p));
            quote!(#kin::Pose {
                rotation: #na::Matrix3::<f64>::from_array_storage(#rs),
                position: #na::Vector3::<f64>::from_array_storage(#ps),
            })
        });
        let names = frames.iter().map(|o| o.name.to_string());
        let count = lit(frames.len());
        let doc = doc_attrs(
            "The poses of every frame output of (t, q), in the order of `FRAME_POSES`, \
             from one program: what the frames share (a robot's chain of links) is \
             computed once, as Pinocchio's `forwardKinematics` + \
             `updateFramePlacements`. Each is the same pose as the frame's own method \
             (to round-off: the sums may be associated differently).",
            true,
        );
        quote! {
            /// The names of the frame outputs [`Self::frame_poses`] returns, in its order.
            pub const FRAME_POSES: [&'static str; #count] = [#(#names),*];
            #doc
            #[inline]
            #[allow(clippy::all)]
            pub fn frame_poses(&self, #params) -> [#kin::Pose; #count] {
                #stmts
                [#(#poses),*]
            }
        }
    }

    /// The straight-line program of `roots` rendered as statements, its
    /// results, and the parameter list of a method taking `args` (the
    /// arguments the program does not read named `_t`, `_q`, `_v`).
    fn render_roots(
        &self,
        roots: &[Id],
        args: Args,
        sigs: &Signatures,
    ) -> (TokenStream, Vec<TokenStream>, TokenStream) {
        let m = &self.model;
        let Signatures { t, q, v, .. } = sigs;
        let program = Program::optimized(&self.graph, roots);
        let vel_names = velocity_names(m);
        let symbol = |s: Sym| -> TokenStream {
            match s {
                Sym::Time => quote!(#t),
                Sym::Param(i) => {
                    let p = &m.params[i as usize].local;
                    quote!(#p)
                }
                Sym::Coord(i) => {
                    let c = &m.coords[i as usize].local;
                    quote!(#c)
                }
                Sym::Vel(i) => {
                    let c = &vel_names[i as usize];
                    quote!(#c)
                }
                Sym::Input(_) | Sym::Var(_) => {
                    unreachable!("outputs depend on neither inputs nor integration variables")
                }
            }
        };
        let bind = |s: Sym| -> TokenStream {
            match s {
                Sym::Time => TokenStream::new(),
                Sym::Param(i) => {
                    let p = &m.params[i as usize];
                    let (local, field) = (&p.local, p.field());
                    quote!(let #local: f64 = #field;)
                }
                Sym::Coord(i) => {
                    let c = &m.coords[i as usize].local;
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #q[#il];)
                }
                Sym::Vel(i) => {
                    let c = &vel_names[i as usize];
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #v[#il];)
                }
                Sym::Input(_) | Sym::Var(_) => {
                    unreachable!("outputs depend on neither inputs nor integration variables")
                }
            }
        };
        let renderer = Renderer {
            symbol: &symbol,
            prefix: "tmp",
        };
        let (stmts, outs) = renderer.render_with_bindings(&program, Some(&bind));
        let used: HashSet<Sym> = program.symbols.iter().copied().collect();
        let params = sigs.params(args, Side::Inherent, false, |id| {
            let read = used.iter().any(|s| match s {
                Sym::Time => id == t,
                Sym::Coord(_) => id == q,
                Sym::Vel(_) => id == v,
                _ => false,
            });
            if read {
                id.clone()
            } else {
                let mut x = format_ident!("_{}", id);
                x.set_span(Span::mixed_site());
                x
            }
        });
        (stmts, outs, params)
    }

    fn output_method(&self, o: &Output, part: Part, sigs: &Signatures) -> TokenStream {
        let m = &self.model;
        let Signatures { na, krate, nl, .. } = sigs;
        let kin = quote!(#krate::__private::kinematics);
        let args = match (part, o.rates.is_some()) {
            (Part::Value, true) | (Part::Jacobian, _) => Args::Positions,
            _ => Args::Velocities,
        };
        let (stmts, outs, params) = self.render_roots(&Self::output_roots(o, part), args, sigs);
        let columns = |outs: &[TokenStream], rows: usize| -> TokenStream {
            let cols = outs.chunks(rows.max(1)).map(|c| quote!([#(#c),*]));
            quote!(#na::ArrayStorage([#(#cols),*]))
        };
        let reference = Ident::new("reference", Span::mixed_site());
        let name = &o.name;
        let n = m.coords.len();
        let (fname, ret, value, extra, doc) = match (o.shape, part) {
            (shape, Part::Value) => {
                let (ret, value) = match shape {
                    OutputShape::Scalar => (quote!(f64), outs[0].clone()),
                    OutputShape::Vector(len) => {
                        let l = lit(len);
                        let s = columns(&outs, len);
                        (
                            quote!(#na::SVector<f64, #l>),
                            quote!(#na::SVector::<f64, #l>::from_array_storage(#s)),
                        )
                    }
                    OutputShape::Matrix(r, c) => {
                        let (rl, cl) = (lit(r), lit(c));
                        let s = columns(&outs, r);
                        (
                            quote!(#na::SMatrix<f64, #rl, #cl>),
                            quote!(#na::SMatrix::<f64, #rl, #cl>::from_array_storage(#s)),
                        )
                    }
                    OutputShape::Frame => {
                        let (r, p) = outs.split_at(9);
                        let (rs, ps) = (columns(r, 3), columns(p, 3));
                        (
                            quote!(#kin::Pose),
                            quote!(#kin::Pose {
                                rotation: #na::Matrix3::<f64>::from_array_storage(#rs),
                                position: #na::Vector3::<f64>::from_array_storage(#ps),
                            }),
                        )
                    }
                };
                let doc = match (shape, &o.rates) {
                    (OutputShape::Frame, _) => format!(
                        "The pose of the frame output `{name}`: its rotation (its axes in world \
                         axes, as columns) and the position of its origin, derived by \
                         `#[lagrangian]` (Pinocchio's `oMf`). Its entries are the lines \
                         `{name}.R[i][j]` and `{name}.p[i]` of `EQUATIONS`."
                    ),
                    (_, Some(_)) => format!(
                        "The output `{name}`, {}, derived by `#[lagrangian]`; its entries are \
                         the lines `{name}…` of `EQUATIONS`.",
                        shape.describe()
                    ),
                    (_, None) => format!(
                        "The output `{name}`, {}, derived by `#[lagrangian]`; its entries are \
                         the lines `{name}…` of `EQUATIONS`. It depends on q̇, so it has no \
                         velocity, Jacobian or bias acceleration.",
                        shape.describe()
                    ),
                };
                (format_ident!("{}", name), ret, value, None, doc)
            }
            (OutputShape::Frame, part) => {
                let (pose_outs, rest) = outs.split_at(12);
                let (r, p) = pose_outs.split_at(9);
                let (rs, ps) = (columns(r, 3), columns(p, 3));
                let pose = quote!(#kin::Pose {
                    rotation: #na::Matrix3::<f64>::from_array_storage(#rs),
                    position: #na::Vector3::<f64>::from_array_storage(#ps),
                });
                let six = |xs: &[TokenStream]| {
                    let s = columns(xs, 6);
                    quote!(#na::SVector::<f64, 6>::from_array_storage(#s))
                };
                let (suffix, ret, value, doc) = match part {
                    Part::Velocity => (
                        "velocity",
                        quote!(#na::SVector<f64, 6>),
                        {
                            let w = six(rest);
                            quote!(#kin::express_motion(&#pose, &#w, #reference))
                        },
                        format!(
                            "The spatial velocity (linear, angular) of the frame `{name}` in \
                             `reference`: world-aligned (ṗ, ω), local (Rᵀṗ, Rᵀω) or world \
                             (ṗ − ω × p, ω), as Pinocchio's `getFrameVelocity`; see the \
                             runtime's `kinematics` module."
                        ),
                    ),
                    Part::Jacobian => (
                        "jacobian",
                        quote!(#na::SMatrix<f64, 6, #nl>),
                        {
                            let s = columns(rest, 6);
                            quote!(#kin::express_jacobian(
                                &#pose,
                                &#na::SMatrix::<f64, 6, #nl>::from_array_storage(#s),
                                #reference,
                            ))
                        },
                        format!(
                            "The 6 × N geometric Jacobian of the frame `{name}` in `reference` \
                             (linear rows, then angular), as Pinocchio's `computeFrameJacobian`."
                        ),
                    ),
                    _ => (
                        "bias_acceleration",
                        quote!(#na::SVector<f64, 6>),
                        {
                            let (vel, acc) = rest.split_at(6);
                            let (vel, acc) = (six(vel), six(acc));
                            quote!(#kin::express_classical_acceleration(
                                &#pose, &#vel, &#acc, #reference,
                            ))
                        },
                        format!(
                            "The classical acceleration of the frame `{name}` at q̈ = 0 \
                             (linear, angular) in `reference`, as Pinocchio's \
                             `getFrameClassicalAcceleration` after `forwardKinematics(q, v, \
                             0)`: the acceleration is J q̈ plus this."
                        ),
                    ),
                };
                (
                    format_ident!("{}_{}", name, suffix),
                    ret,
                    value,
                    Some(quote!(, #reference: #kin::ReferenceFrame)),
                    doc,
                )
            }
            (shape, part) => {
                let len = shape.rate_len();
                let l = lit(len);
                let (suffix, ret, value, doc) = match part {
                    Part::Jacobian => {
                        let s = columns(&outs, len);
                        (
                            "jacobian",
                            quote!(#na::SMatrix<f64, #l, #nl>),
                            quote!(#na::SMatrix::<f64, #l, #nl>::from_array_storage(#s)),
                            format!(
                                "The Jacobian ∂{name}/∂q ({len} × {n}; a matrix output's entries \
                                 column by column), derived by `#[lagrangian]`."
                            ),
                        )
                    }
                    _ => {
                        let (ret, value) = match shape {
                            OutputShape::Scalar => (quote!(f64), outs[0].clone()),
                            OutputShape::Vector(_) => {
                                let s = columns(&outs, len);
                                (
                                    quote!(#na::SVector<f64, #l>),
                                    quote!(#na::SVector::<f64, #l>::from_array_storage(#s)),
                                )
                            }
                            OutputShape::Matrix(r, c) => {
                                let (rl, cl) = (lit(r), lit(c));
                                let s = columns(&outs, r);
                                (
                                    quote!(#na::SMatrix<f64, #rl, #cl>),
                                    quote!(#na::SMatrix::<f64, #rl, #cl>::from_array_storage(#s)),
                                )
                            }
                            OutputShape::Frame => unreachable!("frames are above"),
                        };
                        if part == Part::Velocity {
                            (
                                "velocity",
                                ret,
                                value,
                                format!(
                                    "The velocity of `{name}`: J q̇ + ∂{name}/∂t, derived by \
                                     `#[lagrangian]`."
                                ),
                            )
                        } else {
                            (
                                "bias_acceleration",
                                ret,
                                value,
                                format!(
                                    "The bias acceleration of `{name}`, its acceleration at \
                                     q̈ = 0: J̇ q̇ + 2 ∂J/∂t q̇ + ∂²{name}/∂t², so that the \
                                     acceleration is J q̈ plus this."
                                ),
                            )
                        }
                    }
                };
                (format_ident!("{}_{}", name, suffix), ret, value, None, doc)
            }
        };
        let mut fname = fname;
        fname.set_span(name.span());
        let doc = doc_attrs(&doc, true);
        let params = match extra {
            Some(extra) => quote!(#params #extra),
            None => params,
        };
        quote! {
            #doc
            #[inline]
            #[allow(clippy::all)]
            pub fn #fname(&self, #params) -> #ret {
                #stmts
                #value
            }
        }
    }

    /// `impl Outputs<N>`: the table and `write_output`, through the
    /// inherent methods.
    fn outputs_impl(&self, sigs: &Signatures) -> TokenStream {
        let Signatures {
            t,
            q,
            v,
            na,
            krate,
            nl,
            ..
        } = sigs;
        let kin = quote!(#krate::__private::kinematics);
        let name = &self.model.name;
        let id = |s: &str| Ident::new(s, Span::mixed_site());
        let (index, quantity, out) = (id("index"), id("quantity"), id("out"));
        let specs = self.outputs.iter().map(|o| {
            let oname = o.name.to_string();
            let shape = match o.shape {
                OutputShape::Scalar => quote!(#kin::Shape::Scalar),
                OutputShape::Vector(n) => {
                    let n = lit(n);
                    quote!(#kin::Shape::Vector(#n))
                }
                OutputShape::Matrix(r, c) => {
                    let (r, c) = (lit(r), lit(c));
                    quote!(#kin::Shape::Matrix(#r, #c))
                }
                OutputShape::Frame => quote!(#kin::Shape::Frame),
            };
            let moving = o.rates.is_none();
            quote!(#kin::OutputSpec { name: #oname, shape: #shape, depends_on_velocity: #moving })
        });
        let mut arms = Vec::new();
        for (k, o) in self.outputs.iter().enumerate() {
            let kl = lit(k);
            let base = &o.name;
            let value_args = if o.rates.is_some() {
                quote!(#t, #q)
            } else {
                quote!(#t, #q, #v)
            };
            let write = |call: TokenStream, shape: OutputShape| match shape {
                OutputShape::Scalar => quote!(#out[0] = #call),
                _ => quote!(#out.copy_from_slice(#call.as_slice())),
            };
            let value = match o.shape {
                OutputShape::Frame => {
                    quote!(#out.copy_from_slice(&self.#base(#value_args).to_flat()))
                }
                shape => write(quote!(self.#base(#value_args)), shape),
            };
            arms.push(quote!((#kl, #kin::Quantity::Value) => #value,));
            if o.rates.is_some() {
                let lwa = quote!(#kin::ReferenceFrame::LocalWorldAligned);
                let (vel, jac, bias) = (
                    format_ident!("{}_velocity", base),
                    format_ident!("{}_jacobian", base),
                    format_ident!("{}_bias_acceleration", base),
                );
                let (vel, jac, bias) = match o.shape {
                    OutputShape::Frame => (
                        quote!(#out.copy_from_slice(self.#vel(#t, #q, #v, #lwa).as_slice())),
                        quote!(#out.copy_from_slice(self.#jac(#t, #q, #lwa).as_slice())),
                        quote!(#out.copy_from_slice(self.#bias(#t, #q, #v, #lwa).as_slice())),
                    ),
                    shape => (
                        write(quote!(self.#vel(#t, #q, #v)), shape),
                        quote!(#out.copy_from_slice(self.#jac(#t, #q).as_slice())),
                        write(quote!(self.#bias(#t, #q, #v)), shape),
                    ),
                };
                arms.push(quote! {
                    (#kl, #kin::Quantity::Velocity) => #vel,
                    (#kl, #kin::Quantity::Jacobian) => #jac,
                    (#kl, #kin::Quantity::BiasAcceleration) => #bias,
                });
            }
        }
        let body = if self.outputs.is_empty() {
            quote! {
                let _ = (#index, #quantity, #t, #q, #v, #out);
                ::core::unreachable!("this system has no outputs")
            }
        } else {
            quote! {
                match (#index, #quantity) {
                    #(#arms)*
                    _ => ::core::unreachable!(
                        "`Outputs::write_output` is called with an output's index and a quantity it has"
                    ),
                }
            }
        };
        quote! {
            #[automatically_derived]
            impl #kin::Outputs<#nl> for #name {
                const OUTPUTS: &'static [#kin::OutputSpec] = &[#(#specs),*];
                #[allow(clippy::all)]
                fn write_output(
                    &self,
                    #index: usize,
                    #quantity: #kin::Quantity,
                    #t: f64,
                    #q: &#na::SVector<f64, #nl>,
                    #v: &#na::SVector<f64, #nl>,
                    #out: &mut [f64],
                ) {
                    #body
                }
            }
        }
    }
}
