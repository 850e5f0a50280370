<aev-vehicle xmlns:x="urn:x" id="ns" x:a="1">
 <x:body/>
</aev-vehicle>
