"""Files in and out.

Reading a user's input files (regular files only, size-limited) and writing
outputs whole or not at all.
"""
