//! Random systems (bodies, chains, rotors, springs, forces, dissipation),
//! their states, and the `#[lagrangian]` declaration of each.

use super::*;

#[derive(Debug, Clone)]
pub(crate) struct Body {
    /// Position relative to the previous body's (`p_{b-1} + [..]`).
    pub(crate) chained: bool,
    pub(crate) offset: [E; 3],
}

/// `½ j (1 + w²) dt(s)²`: a rotation by the angle `s(q, t)` with a
/// configuration-dependent inertia.
#[derive(Debug, Clone)]
pub(crate) struct Rotor {
    pub(crate) weight: E,
    pub(crate) angle: E,
}

#[derive(Debug, Clone)]
pub(crate) enum Forces {
    None,
    /// `forces = [..]`, trees of q, q̇, u and t.
    Direct(Vec<E>),
    /// `power = Σ Qᵢ dt(qᵢ)`, Qᵢ trees of q, u and t.
    Power(Vec<E>),
}

#[derive(Debug, Clone)]
pub(crate) struct System {
    pub(crate) n: usize,
    pub(crate) inputs: usize,
    pub(crate) bodies: Vec<Body>,
    pub(crate) rotors: Vec<Rotor>,
    /// `free` more parameters `c0..`.
    pub(crate) free: usize,
    /// `a(q, t) dt(q_i)` in T.
    pub(crate) gyro: Option<(E, usize)>,
    pub(crate) potential: E,
    pub(crate) forces: Forces,
    /// `½ (Σ aᵢ dt(qᵢ))²`.
    pub(crate) dissipation: Option<Vec<E>>,
}

impl System {
    /// Field names, in order: `m_b`, `k_i`, `j_r`, `c_k`.
    pub(crate) fn names(&self) -> Vec<String> {
        let m = (0..self.bodies.len()).map(|b| format!("m{b}"));
        let k = (0..self.n).map(|i| format!("k{i}"));
        let j = (0..self.rotors.len()).map(|r| format!("j{r}"));
        let c = (0..self.free).map(|i| format!("c{i}"));
        m.chain(k).chain(j).chain(c).collect()
    }
    pub(crate) fn mass(&self, b: usize) -> usize {
        b
    }
    pub(crate) fn stiffness(&self, i: usize) -> usize {
        self.bodies.len() + i
    }
    pub(crate) fn inertia(&self, r: usize) -> usize {
        self.bodies.len() + self.n + r
    }
    pub(crate) fn params(&self) -> usize {
        self.bodies.len() + self.n + self.rotors.len() + self.free
    }
}

#[derive(Debug, Clone)]
pub(crate) struct State {
    pub(crate) p: Vec<f64>,
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) u: Vec<f64>,
    pub(crate) t: f64,
}

impl State {
    pub(crate) fn env(&self) -> Env<'_, f64> {
        Env {
            p: &self.p,
            q: &self.q,
            qd: &self.qd,
            u: &self.u,
            t: self.t,
        }
    }
}

pub(crate) fn state(
    n: usize,
    bodies: usize,
    rotors: usize,
    free: usize,
    inputs: usize,
) -> impl Strategy<Value = State> {
    let positive = |k: usize, lo: f64, hi: f64| prop::collection::vec(lo..hi, k);
    (
        positive(bodies, 0.5, 2.0),
        positive(n, 0.05, 1.0),
        positive(rotors, 0.1, 1.0),
        prop::collection::vec(-2.0f64..2.0, free),
        prop::collection::vec(-1.5f64..1.5, n),
        prop::collection::vec(-2.0f64..2.0, n),
        prop::collection::vec(-2.0f64..2.0, inputs),
        -2.0f64..2.0,
    )
        .prop_map(|(m, k, j, c, q, qd, u, t)| State {
            p: m.into_iter().chain(k).chain(j).chain(c).collect(),
            q,
            qd,
            u,
            t,
        })
}

pub(crate) fn system() -> impl Strategy<Value = (System, Vec<State>)> {
    (
        1..=4usize,
        1..=3usize,
        0..=2usize,
        0..=2usize,
        1..=3usize,
        any::<bool>(),
        0..3u8,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_flat_map(|(n, nb, inputs, nr, free, time, fmode, diss, gyro)| {
            let np = nb + n + nr + free;
            let geo = || expr(leaf(n, np, time, false, 0));
            let force = expr(leaf(n, np, time, true, inputs));
            let power = expr(leaf(n, np, time, false, inputs));
            let bodies = prop::collection::vec(
                (any::<bool>(), [geo(), geo(), geo()])
                    .prop_map(|(chained, offset)| Body { chained, offset }),
                nb,
            );
            let rotors = prop::collection::vec(
                (geo(), geo()).prop_map(|(weight, angle)| Rotor { weight, angle }),
                nr,
            );
            let gyro = if gyro {
                (geo(), 0..n).prop_map(Some).boxed()
            } else {
                Just(None).boxed()
            };
            let forces = match fmode {
                0 => Just(Forces::None).boxed(),
                1 => prop::collection::vec(force, n)
                    .prop_map(Forces::Direct)
                    .boxed(),
                _ => prop::collection::vec(power, n)
                    .prop_map(Forces::Power)
                    .boxed(),
            };
            let dissipation = if diss {
                prop::collection::vec(geo(), n).prop_map(Some).boxed()
            } else {
                Just(None).boxed()
            };
            let states = prop::collection::vec(state(n, nb, nr, free, inputs), STATES);
            (bodies, rotors, gyro, geo(), forces, dissipation, states).prop_map(
                move |(bodies, rotors, gyro, potential, forces, dissipation, states)| {
                    let sys = System {
                        n,
                        inputs,
                        bodies,
                        rotors,
                        free,
                        gyro,
                        potential,
                        forces,
                        dissipation,
                    };
                    (sys, states)
                },
            )
        })
}

/// The attribute and the struct of the system.
pub(crate) fn declaration(sys: &System) -> (TokenStream, TokenStream) {
    let names = sys.names();
    let t = |e: &E| tokens(e, &names);
    let ident = |i: usize| format_ident!("{}", names[i]);
    let q = |i: usize| format_ident!("q{i}");
    let qs = (0..sys.n).map(q);
    let mut attr = quote!(coordinates(#(#qs),*),);
    if sys.inputs > 0 {
        let us = (0..sys.inputs).map(|i| format_ident!("u{i}"));
        // Random forces need not use every input.
        attr.extend(quote!(inputs(#(#us),*), allow(unused_inputs),));
    }
    let mut kinetic = Vec::new();
    for (b, body) in sys.bodies.iter().enumerate() {
        let p = format_ident!("p{b}");
        let [x, y, z] = [t(&body.offset[0]), t(&body.offset[1]), t(&body.offset[2])];
        if body.chained && b > 0 {
            let prev = format_ident!("p{}", b - 1);
            attr.extend(quote!(let #p = #prev + [#x, #y, #z],));
        } else {
            attr.extend(quote!(let #p = [#x, #y, #z],));
        }
        let m = ident(sys.mass(b));
        kinetic.push(quote!(0.5 * #m * dt(#p).norm_squared()));
    }
    for i in 0..sys.n {
        let (k, q) = (ident(sys.stiffness(i)), q(i));
        kinetic.push(quote!(0.5 * #k * dt(#q).powi(2)));
    }
    for (r, rotor) in sys.rotors.iter().enumerate() {
        let (j, w, s) = (ident(sys.inertia(r)), t(&rotor.weight), t(&rotor.angle));
        kinetic.push(quote!(0.5 * #j * (1.0 + (#w).powi(2)) * dt(#s).powi(2)));
    }
    if let Some((a, i)) = &sys.gyro {
        let (a, q) = (t(a), q(*i));
        kinetic.push(quote!(#a * dt(#q)));
    }
    let v = t(&sys.potential);
    attr.extend(quote!(kinetic = #(#kinetic)+*, potential = #v,));
    match &sys.forces {
        Forces::None => {}
        Forces::Direct(f) => {
            let f = f.iter().map(t);
            attr.extend(quote!(forces = [#(#f),*],));
        }
        Forces::Power(f) => {
            let terms = f.iter().enumerate().map(|(i, f)| {
                let (f, q) = (t(f), q(i));
                quote!(#f * dt(#q))
            });
            attr.extend(quote!(power = #(#terms)+*,));
        }
    }
    if let Some(a) = &sys.dissipation {
        let terms = a.iter().enumerate().map(|(i, a)| {
            let (a, q) = (t(a), q(i));
            quote!(#a * dt(#q))
        });
        attr.extend(quote!(dissipation = 0.5 * (#(#terms)+*).powi(2),));
    }
    let fields = names.iter().map(|n| format_ident!("{n}"));
    let item = quote!(pub struct RandomSystem { #(pub #fields: f64),* });
    (attr, item)
}
