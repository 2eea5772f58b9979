//! Prints the modelDescription.xml generated from the variable table.
//! `cargo run --example model_description > modelDescription.xml`
fn main() {
    print!("{}", wormgear::fmi::xml::model_description());
}
