# Broken: nothing but comments.
# The model file is empty.
