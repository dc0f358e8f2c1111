fn main() {
    let src = std::fs::read_to_string(std::env::args().nth(1).unwrap()).unwrap();
    let m = match naga::front::wgsl::parse_str(&src) {
        Ok(m) => m,
        Err(e) => {
            println!("{}", e.emit_to_string(&src));
            return;
        }
    };
    let mut v = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    );
    match v.validate(&m) {
        Ok(_) => println!("valid"),
        Err(e) => println!("{}", e.emit_to_string(&src)),
    }
}
