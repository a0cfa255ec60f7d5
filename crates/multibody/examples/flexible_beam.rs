//! A two-mode flexible beam on a revolute joint: prints M(q), C p and F.
//!
//! `cargo run --release -p poincare-multibody --example flexible_beam`

use poincare_multibody::{Emit, EquationsReport, create_model_sim, models};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let eq = create_model_sim(&models::flexible_beam()?)?;
    println!("{}", EquationsReport::new(&eq, &[]).render(Emit::Text));
    println!("strain energy + gravity: {}", eq.potential_energy);
    println!("dissipation: {}", eq.dissipation);
    Ok(())
}
