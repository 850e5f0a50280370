<?xml version="1.0"?>
<!DOCTYPE aev-vehicle [
 <!ENTITY x SYSTEM "file:///etc/hostname">
]>
<aev-vehicle id="&x;"/>
