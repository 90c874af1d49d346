use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
)]
pub struct Cart<T> {
    pub m: f64,
    pub tag: core::marker::PhantomData<T>,
}

fn main() {}
