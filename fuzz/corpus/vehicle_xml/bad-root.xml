<vehicle id="x"/>
