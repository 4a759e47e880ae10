fn main() -> std::process::ExitCode {
    aor_campaign::cli::main()
}
