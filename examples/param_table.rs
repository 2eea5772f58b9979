//! Prints the parameter table as Markdown (the README's table is this output).
fn main() {
    print!("{}", wormgear::params::markdown_table());
}
