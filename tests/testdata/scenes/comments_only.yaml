# a scene file with only comments

   # and blank lines
