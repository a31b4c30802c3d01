"""The generated parameter reference: config/param_fields.json from the compiled cores
(param_fields) and docs/parameters.md from it and the Python dataclasses (param_docs)."""
