"""The FMI 2.0 headers that hydro export --fmu compiles against (2-clause BSD, see LICENSE.txt)."""
