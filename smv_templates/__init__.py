"""Jinja2 templates for SMV text, shipped as package data.

Owns the templates from which the model, planning problems and verification
problems are rendered as SMV for the NuSMV backend.
"""
