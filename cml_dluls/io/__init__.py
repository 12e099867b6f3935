"""File formats: readers and writers of the legacy input and output files.

Physics modules never open files; everything that touches the disk lives here.
"""
