"""Files in and out: the YAML configuration loaders and their schemas (:mod:`emdopt.io.config`),
bounded reads, atomic writes, CSV and JSON text (:mod:`emdopt.io.files`), and transactional output
folders with their manifest (:mod:`emdopt.io.outdir`). The numerical core never reads or writes a
file; these modules are where the library and the command line do."""
