"""Shared service kit: every shore service is built from these parts."""
