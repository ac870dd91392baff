"""The application layer: the part pipeline, the JSON and HTML reports, pictures and the command line."""
