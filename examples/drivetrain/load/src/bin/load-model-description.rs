//! Prints Load.fmu's modelDescription.xml (fmu-pack packs it with the library).
fn main() {
    print!("{}", fmi::simple::model_description::<load::Load>());
}
