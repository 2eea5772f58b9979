//! Prints the modelDescription.xml generated from the variable table.
//! `cargo run --example model_description > modelDescription.xml`
fn main() {
    print!("{}", wormgear::fmu::xml::model_description());
}
