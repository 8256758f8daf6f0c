//! placeholder, replaced by the kinematics benches
fn main() {}
