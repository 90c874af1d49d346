//! Lagrange's equation, d/dt(∂L/∂q̇) − ∂L/∂q = Q, in the form M(t, q) q̈ = f.
//!
//! With L = T − V and momenta p = ∂L/∂q̇:
//!
//! - M = ∂p/∂q̇ (symmetric: only j ≥ i is derived);
//! - f = Q + ∂L/∂q − (∂p/∂q) q̇ − ∂p/∂t, where the last two terms are the
//!   time derivative of p with the velocities held fixed, computed as one
//!   directional derivative along {t: 1, qᵢ: q̇ᵢ} rather than a full Jacobian.
//!
//! Q is given directly, or as the power P it delivers (Qᵢ = ∂P/∂q̇ᵢ, P linear
//! in q̇), minus ∂D/∂q̇ᵢ for a Rayleigh dissipation function D.

use crate::diff::Differentiator;
use crate::expr::{Graph, Id, Kinds, Sym};

/// How the generalized forces are declared.
#[derive(Debug, Clone)]
pub enum Forces {
    /// No non-conservative forces.
    None,
    /// Q given component by component.
    Direct(Vec<Id>),
    /// The power P = Q·q̇ the forces deliver.
    Power(Id),
}

/// What a system declares, lowered to expressions.
#[derive(Debug, Clone)]
pub struct Declaration {
    /// Number of coordinates N.
    pub coordinates: usize,
    /// Kinetic energy T(t, q, q̇).
    pub kinetic: Id,
    /// Potential energy V(t, q).
    pub potential: Id,
    /// Non-conservative forces.
    pub forces: Forces,
    /// Rayleigh dissipation function D(t, q, q̇), if any.
    pub dissipation: Option<Id>,
}

/// The mass matrix M, symmetric, by its structurally nonzero entries: the
/// memory and every pass over it are proportional to those, not to N² (a
/// diagonal M of 10⁴ coordinates is 10⁴ entries). `m[(i, j)]` is the entry's
/// id, the constant 0 off the pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct MassMatrix {
    n: usize,
    zero: Id,
    /// Row i of the upper triangle: `(j, M[i][j])` for j ≥ i, ascending,
    /// the entries that are not the constant 0.
    rows: Vec<Vec<(usize, Id)>>,
}

impl MassMatrix {
    /// The dimension N.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The constant 0 (the id of every entry off the pattern).
    pub fn zero(&self) -> Id {
        self.zero
    }

    /// `M[i][j]` (the same id as `M[j][i]`).
    pub fn get(&self, i: usize, j: usize) -> Id {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        let row = &self.rows[a];
        match row.binary_search_by_key(&b, |&(c, _)| c) {
            Ok(k) => row[k].1,
            Err(_) => self.zero,
        }
    }

    /// The nonzero entries of the upper triangle, `(i, j, M[i][j])` with
    /// i ≤ j, row by row: equally the lower triangle's, `(j, i)`, column by
    /// column.
    pub fn upper(&self) -> impl Iterator<Item = (usize, usize, Id)> + '_ {
        self.rows
            .iter()
            .enumerate()
            .flat_map(|(i, row)| row.iter().map(move |&(j, id)| (i, j, id)))
    }

    /// How many entries of the upper triangle are nonzero.
    pub fn upper_count(&self) -> usize {
        self.rows.iter().map(Vec::len).sum()
    }

    /// How many of the N² entries are nonzero (both triangles).
    pub fn nonzero_count(&self) -> usize {
        self.upper()
            .map(|(i, j, _)| if i == j { 1 } else { 2 })
            .sum()
    }

    /// Every entry, `[i][j]`: N² ids, for tests and small systems.
    pub fn to_dense(&self) -> Vec<Vec<Id>> {
        (0..self.n)
            .map(|i| (0..self.n).map(|j| self.get(i, j)).collect())
            .collect()
    }

    /// The same pattern with each nonzero entry's id replaced by `f(id)`
    /// (which must not be 0), row by row.
    pub fn map(&self, mut f: impl FnMut(Id) -> Id) -> MassMatrix {
        MassMatrix {
            n: self.n,
            zero: self.zero,
            rows: self
                .rows
                .iter()
                .map(|row| row.iter().map(|&(j, id)| (j, f(id))).collect())
                .collect(),
        }
    }
}

impl std::ops::Index<(usize, usize)> for MassMatrix {
    type Output = Id;

    fn index(&self, (i, j): (usize, usize)) -> &Id {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        let row = &self.rows[a];
        match row.binary_search_by_key(&b, |&(c, _)| c) {
            Ok(k) => &row[k].1,
            Err(_) => &self.zero,
        }
    }
}

/// The derived equations of motion.
#[derive(Debug, Clone)]
pub struct Equations {
    /// M, symmetric, by its nonzero entries.
    pub mass: MassMatrix,
    /// f with M q̈ = f.
    pub forcing: Vec<Id>,
    /// Generalized momenta p = ∂L/∂q̇.
    pub momenta: Vec<Id>,
    /// Generalized forces Q (including dissipation).
    pub forces: Vec<Id>,
    /// Kinetic energy T.
    pub kinetic: Id,
    /// Potential energy V.
    pub potential: Id,
}

/// Why a declaration has no equations of motion of the form M(t, q) q̈ = f.
#[derive(Debug, Clone, PartialEq)]
pub enum DeriveError {
    /// T depends on an input.
    KineticDependsOnInput,
    /// V depends on a velocity or an input.
    PotentialDependsOn(&'static str),
    /// `M[i][j]` depends on the velocities: T is not quadratic in q̇.
    KineticNotQuadratic {
        /// Row.
        i: usize,
        /// Column.
        j: usize,
    },
    /// ∂P/∂q̇ᵢ still depends on q̇: the power is not linear in the velocities.
    PowerNotLinear {
        /// Coordinate index.
        i: usize,
    },
    /// P does not vanish when every velocity is zero.
    PowerAtRest,
    /// `forces` does not have one component per coordinate.
    ForceCount {
        /// Components given.
        given: usize,
        /// Coordinates.
        expected: usize,
    },
    /// The dissipation function depends on an input.
    DissipationDependsOnInput,
    /// The node budget was exceeded while deriving.
    OverBudget,
    /// M has more nonzero entries in its upper triangle than `limit`.
    MassEntries {
        /// The bound given to [`derive_bounded`].
        limit: usize,
    },
}

/// Derives M and f from a declaration.
pub fn derive(
    g: &mut Graph,
    d: &mut Differentiator,
    decl: &Declaration,
) -> Result<Equations, DeriveError> {
    derive_bounded(g, d, decl, usize::MAX)
}

/// [`derive()`], failing with [`DeriveError::MassEntries`] once the upper
/// triangle of M has more than `max_mass_entries` nonzero entries: the
/// node budget does not bound them (a dense M of one repeated node is N²/2
/// entries of O(N) nodes), and the emit budget passes its own value here so
/// such a declaration stops early instead of deriving N² entries first.
pub fn derive_bounded(
    g: &mut Graph,
    d: &mut Differentiator,
    decl: &Declaration,
    max_mass_entries: usize,
) -> Result<Equations, DeriveError> {
    let n = decl.coordinates;
    if g.kinds(decl.kinetic).has(Kinds::INPUT) {
        return Err(DeriveError::KineticDependsOnInput);
    }
    if g.kinds(decl.potential).has(Kinds::VEL) {
        return Err(DeriveError::PotentialDependsOn("a velocity"));
    }
    if g.kinds(decl.potential).has(Kinds::INPUT) {
        return Err(DeriveError::PotentialDependsOn("an input"));
    }
    let lagrangian = g.sub(decl.kinetic, decl.potential);
    let vel = |i: usize| Sym::Vel(i as u32);
    let coord = |i: usize| Sym::Coord(i as u32);

    let momenta: Vec<Id> = (0..n).map(|i| d.partial(g, lagrangian, vel(i))).collect();
    // Upper triangle by rows, its nonzero entries; the lower one mirrors it
    // (same ids). Only the j within pᵢ's coordinate span can give a nonzero
    // ∂pᵢ/∂q̇ⱼ (and outside it the derivative would make no node).
    let zero = g.constant(0.0);
    let mut rows: Vec<Vec<(usize, Id)>> = Vec::with_capacity(n);
    let mut entries = 0usize;
    for (i, &p) in momenta.iter().enumerate() {
        let mut row = Vec::new();
        let js = match g.coordinate_span(p) {
            Some((lo, hi)) => (lo as usize).max(i)..(hi as usize).saturating_add(1).min(n),
            None => i..i,
        };
        for j in js {
            let mij = d.partial(g, p, vel(j));
            if g.kinds(mij).has(Kinds::VEL | Kinds::INPUT) {
                return Err(DeriveError::KineticNotQuadratic { i, j });
            }
            if !g.is_zero(mij) {
                row.push((j, mij));
            }
        }
        entries = entries.saturating_add(row.len());
        rows.push(row);
        if g.over_budget() {
            return Err(DeriveError::OverBudget);
        }
        if entries > max_mass_entries {
            return Err(DeriveError::MassEntries {
                limit: max_mass_entries,
            });
        }
    }
    let mass = MassMatrix { n, zero, rows };
    let forces = generalized_forces(g, d, decl)?;

    // d/dt with q̇ held fixed: seeds t → 1, qᵢ → q̇ᵢ.
    let along_motion = d.along_motion(g, n);
    let mut forcing = Vec::with_capacity(n);
    for i in 0..n {
        let dl_dq = d.partial(g, lagrangian, coord(i));
        let dp_dt = d.derive(g, momenta[i], along_motion);
        let fi = g.sum(&[(forces[i], 1.0), (dl_dq, 1.0), (dp_dt, -1.0)]);
        forcing.push(crate::factor::distribute_once(g, fi));
        if g.over_budget() {
            return Err(DeriveError::OverBudget);
        }
    }
    Ok(Equations {
        mass,
        forcing,
        momenta,
        forces,
        kinetic: decl.kinetic,
        potential: decl.potential,
    })
}

fn generalized_forces(
    g: &mut Graph,
    d: &mut Differentiator,
    decl: &Declaration,
) -> Result<Vec<Id>, DeriveError> {
    let n = decl.coordinates;
    let vel = |i: usize| Sym::Vel(i as u32);
    let mut q = match &decl.forces {
        Forces::None => vec![g.constant(0.0); n],
        Forces::Direct(v) => {
            if v.len() != n {
                return Err(DeriveError::ForceCount {
                    given: v.len(),
                    expected: n,
                });
            }
            v.clone()
        }
        Forces::Power(p) => {
            let p = *p;
            let mut q = Vec::with_capacity(n);
            for i in 0..n {
                let qi = d.partial(g, p, vel(i));
                if g.kinds(qi).has(Kinds::VEL) {
                    return Err(DeriveError::PowerNotLinear { i });
                }
                q.push(qi);
            }
            let zero = g.constant(0.0);
            let at_rest = g.substitute(p, &|s| matches!(s, Sym::Vel(_)).then_some(zero));
            if !g.is_zero(at_rest) {
                return Err(DeriveError::PowerAtRest);
            }
            q
        }
    };
    if let Some(dis) = decl.dissipation {
        if g.kinds(dis).has(Kinds::INPUT) {
            return Err(DeriveError::DissipationDependsOnInput);
        }
        for (i, qi) in q.iter_mut().enumerate() {
            let dd = d.partial(g, dis, vel(i));
            *qi = g.sub(*qi, dd);
        }
    }
    Ok(q)
}

/// A matrix of expressions by its entries that are not the constant 0,
/// row by row: memory and every pass over it are proportional to those.
/// `m[(i, k)]` is the entry's id, the constant 0 off the pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseMatrix {
    cols: usize,
    zero: Id,
    /// Row i: `(k, m[i][k])`, k ascending.
    rows: Vec<Vec<(usize, Id)>>,
}

impl SparseMatrix {
    /// Rows.
    pub fn rows(&self) -> usize {
        self.rows.len()
    }

    /// Columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// `m[i][k]`.
    pub fn get(&self, i: usize, k: usize) -> Id {
        let row = &self.rows[i];
        match row.binary_search_by_key(&k, |&(c, _)| c) {
            Ok(x) => row[x].1,
            Err(_) => self.zero,
        }
    }

    /// The nonzero entries `(i, k, m[i][k])`, row by row.
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize, Id)> + '_ {
        self.rows
            .iter()
            .enumerate()
            .flat_map(|(i, row)| row.iter().map(move |&(k, id)| (i, k, id)))
    }

    /// How many entries are nonzero.
    pub fn nonzero_count(&self) -> usize {
        self.rows.iter().map(Vec::len).sum()
    }

    /// Every entry, `[i][k]`: for tests and small systems.
    pub fn to_dense(&self) -> Vec<Vec<Id>> {
        (0..self.rows.len())
            .map(|i| (0..self.cols).map(|k| self.get(i, k)).collect())
            .collect()
    }

    /// The same pattern with each nonzero entry's id replaced by `f(id)`
    /// (which must not be 0), row by row.
    pub fn map(&self, mut f: impl FnMut(Id) -> Id) -> SparseMatrix {
        SparseMatrix {
            cols: self.cols,
            zero: self.zero,
            rows: self
                .rows
                .iter()
                .map(|row| row.iter().map(|&(k, id)| (k, f(id))).collect())
                .collect(),
        }
    }
}

impl std::ops::Index<(usize, usize)> for SparseMatrix {
    type Output = Id;

    fn index(&self, (i, k): (usize, usize)) -> &Id {
        let row = &self.rows[i];
        match row.binary_search_by_key(&k, |&(c, _)| c) {
            Ok(x) => &row[x].1,
            Err(_) => &self.zero,
        }
    }
}

/// Symbolic Jacobians of the equations of motion, for linearization, by
/// their entries that are not the constant 0.
#[derive(Debug, Clone)]
pub struct Jacobians {
    /// ∂fᵢ/∂q_k at `(i, k)`.
    pub forcing_q: SparseMatrix,
    /// ∂fᵢ/∂q̇_k at `(i, k)`.
    pub forcing_v: SparseMatrix,
    /// ∂fᵢ/∂u_k at `(i, k)`.
    pub forcing_u: SparseMatrix,
    /// The nonzero `∂M[i][j]/∂q_k`, i ≤ j, as `(k, i, j, id)`: k ascending,
    /// then in the order of [`MassMatrix::upper`] (symmetric in i, j: the
    /// entry (j, i) is the same id).
    pub mass_q: Vec<(usize, usize, usize, Id)>,
}

impl Jacobians {
    /// How many entries of the N matrices ∂M/∂q_k are nonzero (both
    /// triangles).
    pub fn mass_q_written(&self) -> usize {
        self.mass_q
            .iter()
            .map(|&(_, i, j, _)| if i == j { 1 } else { 2 })
            .sum()
    }
}

/// How many derivatives the Jacobians take, past the bound given to
/// [`jacobians_bounded`] (none is taken then).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooManyDerivatives {
    /// The derivatives the Jacobians would take.
    pub derivatives: usize,
}

/// The coordinate indices `0..n` an expression's span covers (see
/// [`Graph::coordinate_span`]): outside them its derivative along a
/// coordinate or a velocity is 0 and differentiating it makes no node.
fn span_in(g: &Graph, e: Id, n: usize) -> std::ops::Range<usize> {
    match g.coordinate_span(e) {
        Some((lo, hi)) => (lo as usize).min(n)..(hi as usize).saturating_add(1).min(n),
        None => 0..0,
    }
}

/// Differentiates f and M of `eq` with respect to the coordinates, the
/// velocities and the `inputs` inputs. Partial derivatives share the
/// differentiator's memo with the derivation, so subterms already
/// differentiated are reused.
pub fn jacobians(
    g: &mut Graph,
    d: &mut Differentiator,
    eq: &Equations,
    inputs: usize,
) -> Jacobians {
    jacobians_bounded(g, d, eq, inputs, usize::MAX).expect("no bound")
}

/// [`jacobians()`], taking only the derivatives that can be nonzero: ∂e/∂q_k
/// and ∂e/∂q̇_k for the k in e's coordinate span, ∂e/∂u_k when e depends
/// on an input (the others are the constant 0 and make no node, so the
/// graph is the one every derivative would make). A diagonal M with
/// polynomial energies takes O(N) derivatives, not 2N² + N³. Fails before
/// taking any when there would be more than `max_derivatives` of them
/// (an entry holding a function of the coordinates spans them all).
pub fn jacobians_bounded(
    g: &mut Graph,
    d: &mut Differentiator,
    eq: &Equations,
    inputs: usize,
    max_derivatives: usize,
) -> Result<Jacobians, TooManyDerivatives> {
    let n = eq.forcing.len();
    let has_input = |g: &Graph, e: Id| g.kinds(e).has(Kinds::INPUT);
    // The derivatives to take, counted from the spans alone.
    let mass: Vec<(usize, usize, Id)> = eq.mass.upper().collect();
    let mut count = 0usize;
    for &f in &eq.forcing {
        let w = span_in(g, f, n).len();
        count = count.saturating_add(w.saturating_mul(2));
        if has_input(g, f) {
            count = count.saturating_add(inputs);
        }
    }
    for &(_, _, m) in &mass {
        count = count.saturating_add(span_in(g, m, n).len());
    }
    if count > max_derivatives {
        return Err(TooManyDerivatives { derivatives: count });
    }
    // Past the node budget the derivation has failed (the caller reports
    // it): the remaining entries are left zero rather than derived, so the
    // error comes in the time the budget stands for.
    let zero = g.constant(0.0);
    let mut partial = |g: &mut Graph, e: Id, s: Sym| {
        if g.over_budget() {
            zero
        } else {
            d.partial(g, e, s)
        }
    };
    // Each matrix row by row, k ascending within the row: the order in
    // which every entry was once derived, so the same nodes are made in the
    // same order.
    let mut matrix = |g: &mut Graph,
                      cols: usize,
                      ks: &dyn Fn(&Graph, Id) -> std::ops::Range<usize>,
                      s: &dyn Fn(usize) -> Sym| {
        let rows = eq
            .forcing
            .iter()
            .map(|&f| {
                let mut row = Vec::new();
                for k in ks(g, f) {
                    let x = partial(g, f, s(k));
                    if !g.is_zero(x) {
                        row.push((k, x));
                    }
                }
                row
            })
            .collect();
        SparseMatrix { cols, zero, rows }
    };
    let forcing_q = matrix(g, n, &|g, f| span_in(g, f, n), &|k| Sym::Coord(k as u32));
    let forcing_v = matrix(g, n, &|g, f| span_in(g, f, n), &|k| Sym::Vel(k as u32));
    let forcing_u = matrix(
        g,
        inputs,
        &|g, f| if has_input(g, f) { 0..inputs } else { 0..0 },
        &|k| Sym::Input(k as u32),
    );
    // ∂M/∂q_k, k by k, of the nonzero entries whose span holds k (a zero
    // entry's is zero), in M's order: the entries starting at k join the
    // active set, those ending at k leave it after.
    let mut starts: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut ends: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (e, &(_, _, m)) in mass.iter().enumerate() {
        let r = span_in(g, m, n);
        if !r.is_empty() {
            starts[r.start].push(e);
            ends[r.end - 1].push(e);
        }
    }
    let mut active = std::collections::BTreeSet::new();
    let mut mass_q = Vec::new();
    for k in 0..n {
        active.extend(starts[k].iter().copied());
        for &e in &active {
            let (i, j, m) = mass[e];
            let x = partial(g, m, Sym::Coord(k as u32));
            if !g.is_zero(x) {
                mass_q.push((k, i, j, x));
            }
        }
        for e in &ends[k] {
            active.remove(e);
        }
    }
    Ok(Jacobians {
        forcing_q,
        forcing_v,
        forcing_u,
        mass_q,
    })
}
