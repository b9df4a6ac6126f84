"""Python tools for rrr-runtime: logs, plots, live monitoring and commands over LCM."""
