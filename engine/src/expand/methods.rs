//! The one table of the generated methods. The inherent functions, the
//! `impl System<N, K>` that forwards to them and the stubs emitted on an
//! error are all produced from [`METHODS`], so adding a method is one row
//! here (and, for a new kind of body, one arm in `codegen`).

/// The arguments after `&self`, named `t`, `q`, `v`, `u` in generated code.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Args {
    /// `(t, q)`
    Positions,
    /// `(t, q, v)`
    Velocities,
    /// `(t, q, v, u)`; the inherent method of a system without inputs
    /// takes `(t, q, v)`.
    Inputs,
}

/// What a method returns (N coordinates, K inputs).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Returns {
    /// `f64`
    Scalar,
    /// `SVector<f64, N>`
    Vector,
    /// `SMatrix<f64, N, N>`
    Matrix,
    /// `(SMatrix<f64, N, N>, SVector<f64, N>)`
    MatrixVector,
    /// `Result<SVector<f64, N>, MassMatrixError>`
    Accelerations,
    /// `Result<(SVector<f64, N>, SVector<f64, N>), MassMatrixError>`: q̈ and Q.
    AccelerationsAndForces,
    /// `(∂f/∂q, ∂f/∂q̇, ∂f/∂u)`: two `SMatrix<f64, N, N>` and an
    /// `SMatrix<f64, N, K>`.
    ForcingJacobians,
    /// `[SMatrix<f64, N, N>; N]`
    MatrixArray,
    /// The runtime's `Jacobians<N, K>`.
    Jacobians,
    /// `SVector<f64, C>`, one entry per constraint.
    ConstraintVector,
    /// `SMatrix<f64, C, N>`, one row per constraint.
    ConstraintMatrix,
}

/// Which straight-line program a method is cut from.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Cut {
    /// M, a restriction of [`Cut::MassAndForcing`].
    Mass,
    /// f, a restriction of [`Cut::MassAndForcing`].
    Forcing,
    /// M column by column, then f: the program the other three share.
    MassAndForcing,
    /// M(i, j), i ≥ j, column by column, then f: what the written-out
    /// solve reads; a restriction of [`Cut::MassAndForcing`].
    Solve,
    /// T.
    Kinetic,
    /// V.
    Potential,
    /// Q.
    Forces,
    /// p = ∂L/∂q̇.
    Momenta,
    /// ∂f/∂q, ∂f/∂q̇, ∂f/∂u, each column by column (with `jacobians`).
    ForcingJacobians,
    /// ∂M/∂q_k, each column by column (with `jacobians`).
    MassDerivatives,
    /// φ, 0 in the velocity rows (with constraints).
    ConstraintResidual,
    /// J = [Φ_q; A], column by column (with constraints).
    ConstraintJacobian,
    /// c = [φ_t; b] (with constraints).
    ConstraintBias,
    /// γ with J q̈ = γ (with constraints).
    ConstraintGamma,
}

/// How a method's body is produced.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Body {
    /// The rendered program.
    Program(Cut),
    /// The written-out solve of M q̈ = f over the program of [`Cut::Solve`]
    /// when one is planned; otherwise (`fallback_doc`) the runtime's
    /// Cholesky loop over `mass_matrix_and_forcing`.
    Accelerations,
    /// The same solve with Q beside it, from the solve's program merged
    /// with that of `generalized_forces` (the sines and cosines once, each
    /// value the same bits as from its own method); without a plan,
    /// `accelerations` then `generalized_forces`.
    AccelerationsAndForces,
    /// `forcing_jacobians` and `mass_matrix_derivatives` bundled, with
    /// `jacobians`; otherwise (`fallback_doc`) the trait's
    /// finite-difference default.
    Jacobians,
}

/// Whether the `System` impl forwards to the inherent method.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Forward {
    /// Always (a required method, or a default that generated code beats).
    Always,
    /// When the Jacobians are derived; otherwise the trait's default stays.
    WhenDerived,
    /// Never: an inherent method only.
    Never,
}

/// One generated method.
pub(super) struct Method {
    /// Its name, in the inherent impl and in `System`.
    pub name: &'static str,
    /// Its rustdoc.
    pub doc: &'static str,
    /// Prefixes of the `EQUATIONS` lines appended to the doc, in a text block.
    pub equations: &'static [&'static str],
    /// The rustdoc of the fallback body, for bodies that have one.
    pub fallback_doc: &'static str,
    /// Its arguments after `&self`.
    pub args: Args,
    /// What it returns.
    pub returns: Returns,
    /// How its body is produced.
    pub body: Body,
    /// Whether the `System` impl forwards to it.
    pub forward: Forward,
    /// Emitted only when the attribute asks for `jacobians`.
    pub only_with_jacobians: bool,
    /// Emitted only when the attribute declares `constraints` or
    /// `velocity_constraints` (and forwarded by `impl Constrained`).
    pub only_with_constraints: bool,
}

/// Every generated method, in the order they are emitted.
pub(super) const METHODS: &[Method] = &[
    Method {
        name: "mass_matrix",
        doc: "The mass matrix M(t, q) = ∂²L/∂q̇∂q̇, derived by `#[lagrangian]`.",
        equations: &["M["],
        fallback_doc: "",
        args: Args::Positions,
        returns: Returns::Matrix,
        body: Body::Program(Cut::Mass),
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "forcing",
        doc: "The right-hand side f(t, q, q̇, u) with M q̈ = f: Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t.",
        equations: &["f[", "Q["],
        fallback_doc: "",
        args: Args::Inputs,
        returns: Returns::Vector,
        body: Body::Program(Cut::Forcing),
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "mass_matrix_and_forcing",
        doc: "M and f together, sharing their common subexpressions.",
        equations: &[],
        fallback_doc: "",
        args: Args::Inputs,
        returns: Returns::MatrixVector,
        body: Body::Program(Cut::MassAndForcing),
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "kinetic_energy",
        doc: "Kinetic energy T.",
        equations: &[],
        fallback_doc: "",
        args: Args::Velocities,
        returns: Returns::Scalar,
        body: Body::Program(Cut::Kinetic),
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "potential_energy",
        doc: "Potential energy V.",
        equations: &[],
        fallback_doc: "",
        args: Args::Positions,
        returns: Returns::Scalar,
        body: Body::Program(Cut::Potential),
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "generalized_forces",
        doc: "Generalized (non-conservative) forces Q; the input power is Q·q̇.",
        equations: &[],
        fallback_doc: "",
        args: Args::Inputs,
        returns: Returns::Vector,
        body: Body::Program(Cut::Forces),
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "momenta",
        doc: "Generalized momenta p = ∂L/∂q̇.",
        equations: &[],
        fallback_doc: "",
        args: Args::Velocities,
        returns: Returns::Vector,
        body: Body::Program(Cut::Momenta),
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "accelerations",
        doc: "The accelerations q̈ = M⁻¹ f, by an LDLᵀ factorization written out for\n\
              this M's dimension and zero entries; an error, never NaN, when M is not\n\
              positive definite or M, f are not finite.",
        equations: &[],
        fallback_doc: "The accelerations q̈ = M⁻¹ f by Cholesky factorization; an error,\n\
                       never NaN, when M is not positive definite or not finite.",
        args: Args::Inputs,
        returns: Returns::Accelerations,
        body: Body::Accelerations,
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "accelerations_and_forces",
        doc: "The accelerations q̈ and the generalized forces Q together (what an integrator\n\
              needs for the state and the work ∫ Q·q̇ dt), from one program: the same values\n\
              to the bit as `accelerations` and `generalized_forces`, with what they share\n\
              (sines, cosines) computed once.",
        equations: &[],
        fallback_doc: "The accelerations q̈ and the generalized forces Q together: `accelerations`\n\
                       then `generalized_forces`.",
        args: Args::Inputs,
        returns: Returns::AccelerationsAndForces,
        body: Body::AccelerationsAndForces,
        forward: Forward::Always,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "forcing_jacobians",
        doc: "The Jacobians (∂f/∂q, ∂f/∂q̇, ∂f/∂u) of the right-hand side, derived symbolically.",
        equations: &[],
        fallback_doc: "",
        args: Args::Inputs,
        returns: Returns::ForcingJacobians,
        body: Body::Program(Cut::ForcingJacobians),
        forward: Forward::Never,
        only_with_jacobians: true,
        only_with_constraints: false,
    },
    Method {
        name: "mass_matrix_derivatives",
        doc: "The derivatives ∂M/∂q_k of the mass matrix, one matrix per coordinate, derived symbolically.",
        equations: &[],
        fallback_doc: "",
        args: Args::Positions,
        returns: Returns::MatrixArray,
        body: Body::Program(Cut::MassDerivatives),
        forward: Forward::Never,
        only_with_jacobians: true,
        only_with_constraints: false,
    },
    Method {
        name: "jacobians",
        doc: "∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q_k together, derived symbolically.",
        equations: &[],
        fallback_doc: "∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q_k together, by central finite\n\
                       differences (`jacobians` in `#[lagrangian(...)]` derives them\n\
                       symbolically instead).",
        args: Args::Inputs,
        returns: Returns::Jacobians,
        body: Body::Jacobians,
        forward: Forward::WhenDerived,
        only_with_jacobians: false,
        only_with_constraints: false,
    },
    Method {
        name: "constraint_residual",
        doc: "The constraint residuals: φ(t, q) for the holonomic constraints (the first\n\
              `HOLONOMIC` rows), 0 for the velocity constraints, which have no position\n\
              level.",
        equations: &["phi["],
        fallback_doc: "",
        args: Args::Positions,
        returns: Returns::ConstraintVector,
        body: Body::Program(Cut::ConstraintResidual),
        forward: Forward::Never,
        only_with_jacobians: false,
        only_with_constraints: true,
    },
    Method {
        name: "constraint_jacobian",
        doc: "The constraint Jacobian J(t, q) = [Φ_q; A], one row per constraint, so that\n\
              the velocity-level constraints read J q̇ + c = 0.",
        equations: &[],
        fallback_doc: "",
        args: Args::Positions,
        returns: Returns::ConstraintMatrix,
        body: Body::Program(Cut::ConstraintJacobian),
        forward: Forward::Never,
        only_with_jacobians: false,
        only_with_constraints: true,
    },
    Method {
        name: "constraint_bias",
        doc: "The velocity-level term c(t, q) = [φ_t; b] of J q̇ + c = 0 (zero for\n\
              scleronomic holonomic constraints).",
        equations: &[],
        fallback_doc: "",
        args: Args::Positions,
        returns: Returns::ConstraintVector,
        body: Body::Program(Cut::ConstraintBias),
        forward: Forward::Never,
        only_with_jacobians: false,
        only_with_constraints: true,
    },
    Method {
        name: "constraint_gamma",
        doc: "The right-hand side γ(t, q, q̇) = −D_{t,q}(J q̇ + c) of the acceleration-level\n\
              constraints J q̈ = γ, derived symbolically.",
        equations: &[],
        fallback_doc: "",
        args: Args::Velocities,
        returns: Returns::ConstraintVector,
        body: Body::Program(Cut::ConstraintGamma),
        forward: Forward::Never,
        only_with_jacobians: false,
        only_with_constraints: true,
    },
];

/// The method of the table named `name`.
pub(super) fn by_name(name: &str) -> &'static Method {
    METHODS
        .iter()
        .find(|m| m.name == name)
        .expect("a method of the table")
}
