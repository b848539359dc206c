"""Tests of pgswarm.planning (a package so that test module names do not clash with others)."""
