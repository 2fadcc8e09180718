# steadyfeed default configuration (filled in by the CLI issue).
