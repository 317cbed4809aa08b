"""The interpreter: the command registry and commands, the interpreter, the Session API,
the CLI and the REPL. Nothing below this layer imports it."""
