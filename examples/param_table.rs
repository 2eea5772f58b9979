//! Prints the parameter table as Markdown (docs/parameters.md's table is this output).
fn main() {
    print!("{}", wormgear::params::markdown_table());
}
