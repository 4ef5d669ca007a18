<?xml version="1.0"?>
<!-- no robot -->
<model/>