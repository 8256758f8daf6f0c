//! placeholder, replaced by the dynamics benches
fn main() {}
