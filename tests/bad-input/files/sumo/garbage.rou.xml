this is not a route file
