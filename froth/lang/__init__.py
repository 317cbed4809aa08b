"""The languages: the lark grammars beside their parsers (expressions, the command script,
the datafile reader). Imports no kernel or interpreter."""
